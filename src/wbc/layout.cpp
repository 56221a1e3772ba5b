#include "poise/wbc/layout.hpp"

#include <stdexcept>
#include <string>

namespace poise::wbc {

VariableLayout VariableLayout::make(int nv, int preview_size) {
  if (nv < 7) {
    throw std::invalid_argument(
        "wbc::VariableLayout: nv: expected >= 7 (floating base + joints), got " +
        std::to_string(nv));
  }
  if (preview_size < 1) {
    throw std::invalid_argument("wbc::VariableLayout: preview_size: expected >= 1, got " +
                                std::to_string(preview_size));
  }
  VariableLayout l;
  int offset = 0;
  auto take = [&offset](int size) {
    Block b{offset, size};
    offset += size;
    return b;
  };
  l.qdd = take(nv);
  l.lambda_left = take(kGeneratorsPerFoot);
  l.mu_left = take(kMomentsPerFoot);
  l.lambda_right = take(kGeneratorsPerFoot);
  l.mu_right = take(kMomentsPerFoot);
  l.preview = take(preview_size);
  l.num_variables = offset;
  return l;
}

}  // namespace poise::wbc
