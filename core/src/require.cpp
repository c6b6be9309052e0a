#include "nadir/core/require.hpp"

namespace nadir::core {

std::string requirement_message(std::string_view field, std::string_view value, std::string_view rule,
                                std::string_view hint) {
  std::string m;
  m.append(field).append(" = ").append(value).append(": ").append(rule);
  if (!hint.empty()) m.append(" (").append(hint).append(")");
  return m;
}

}  // namespace nadir::core
