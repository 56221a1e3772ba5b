// What yaml-cpp leaves unchecked: YAML is printable Unicode text, but yaml-cpp passes bad bytes
// through (and reads a NUL in a plain scalar as a lone 0xa0 byte), and it decodes the escapes \N
// and \_ to the single bytes 0x85 and 0xa0 instead of their UTF-8 encodings. A reader that
// writes its documents back as YAML (the scenario reader's to_yaml) needs both checks, or what
// it writes would not parse (findings of the scenario fuzz target).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>

namespace poise::yaml {

// The offset of the first byte that is not part of a well-formed UTF-8 sequence (overlong forms,
// surrogates and code points beyond U+10FFFF included) or that starts a control character YAML
// does not allow (C0 other than tab, line feed and carriage return; DEL; C1 other than NEL), or
// npos; `control` tells which.
std::size_t first_invalid_character(const std::string& text, bool& control);

// Every key and scalar of the document is UTF-8 after YAML's escapes too; throws
// std::invalid_argument "<where>:<line>: a text that is not UTF-8 after its escapes; ...".
// Control characters are fine here (an escape wrote them).
void require_utf8_scalars(const YAML::Node& node, const std::string& where);

}  // namespace poise::yaml
