#include "poise/wbc/layout.hpp"

#include "poise/robot/model.hpp"

#include <stdexcept>
#include <string>

namespace poise::wbc {

VariableLayout VariableLayout::make(int nv, int preview_size) {
  if (nv < robot::kBaseDofs + 1) {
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
  auto foot = [&take] {
    FootVariables f;
    f.lambda = take(kGeneratorsPerFoot);
    f.mu = take(kMomentsPerFoot);
    f.all = Block{f.lambda.offset, kContactVariablesPerFoot};
    return f;
  };
  l.qdd = take(nv);
  l.left = foot();
  l.right = foot();
  l.preview = take(preview_size);
  l.num_variables = offset;
  return l;
}

}  // namespace poise::wbc
