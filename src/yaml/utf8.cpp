#include "poise/yaml/utf8.hpp"

#include <cstdint>
#include <stdexcept>

namespace poise::yaml {

std::size_t first_invalid_character(const std::string& text, bool& control) {
  control = false;
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t size = text.size();
  std::size_t i = 0;
  while (i < size) {
    const unsigned char b = bytes[i];
    int length = 0;
    std::uint32_t min = 0, code = 0;
    if (b < 0x80) {
      if ((b < 0x20 && b != '\t' && b != '\n' && b != '\r') || b == 0x7F) {
        control = true;
        return i;
      }
      ++i;
      continue;
    } else if ((b & 0xE0) == 0xC0) {
      length = 2, min = 0x80, code = b & 0x1F;
    } else if ((b & 0xF0) == 0xE0) {
      length = 3, min = 0x800, code = b & 0x0F;
    } else if ((b & 0xF8) == 0xF0) {
      length = 4, min = 0x10000, code = b & 0x07;
    } else {
      return i;
    }
    if (i + length > size)
      return i;
    for (int k = 1; k < length; ++k) {
      const unsigned char c = bytes[i + k];
      if ((c & 0xC0) != 0x80)
        return i;
      code = (code << 6) | (c & 0x3F);
    }
    if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF))
      return i;
    if (code >= 0x80 && code <= 0x9F && code != 0x85) {
      control = true;
      return i;
    }
    i += length;
  }
  return std::string::npos;
}

void require_utf8_scalars(const YAML::Node& node, const std::string& where) {
  if (node.IsScalar()) {
    // Control characters are fine here (an escape wrote them; to_yaml escapes them back).
    const std::string& text = node.Scalar();
    bool invalid = false;
    for (std::size_t from = 0; from < text.size() && !invalid;) {
      bool control = false;
      const std::size_t bad = first_invalid_character(text.substr(from), control);
      if (bad == std::string::npos)
        break;
      invalid = !control;
      // A C1 control character (U+0080-U+009F) is two bytes.
      from += bad + (static_cast<unsigned char>(text[from + bad]) >= 0x80 ? 2 : 1);
    }
    if (invalid) {
      std::string at = where;
      if (node.Mark().line >= 0)
        at += ":" + std::to_string(node.Mark().line + 1);
      throw std::invalid_argument(
          at +
          ": a text that is not UTF-8 after its escapes; write the character itself (the "
          "escapes \\N and \\_ are not supported)");
    }
  } else if (node.IsSequence()) {
    for (const YAML::Node& item : node)
      require_utf8_scalars(item, where);
  } else if (node.IsMap()) {
    for (const auto& entry : node) {
      require_utf8_scalars(entry.first, where);
      require_utf8_scalars(entry.second, where);
    }
  }
}

}  // namespace poise::yaml
