// Error messages that point into the spec text: "name:line:col: message", the line and a caret.
#include <algorithm>
#include <sstream>
#include <string>
#include <string_view>

#include "nadir/stl/spec.hpp"

namespace nadir::stl {

std::string format_error(std::string_view source_name, std::string_view text, const SourceLoc& loc,
                         std::string_view message) {
  std::ostringstream os;
  if (loc.offset < 0) {
    os << source_name << ": " << message;
    return os.str();
  }
  os << source_name << ":" << loc.line << ":" << loc.column << ": " << message;
  // The offending line, then a caret under the token (tabs kept so the caret lines up).
  const std::size_t off = std::min<std::size_t>(static_cast<std::size_t>(loc.offset), text.size());
  std::size_t begin = text.rfind('\n', off == 0 ? 0 : off - 1);
  begin = (begin == std::string_view::npos || off == 0) ? 0 : begin + 1;
  if (off > 0 && text[off - 1] == '\n') begin = off;
  std::size_t end = text.find('\n', off);
  if (end == std::string_view::npos) end = text.size();
  if (end > begin && text[end - 1] == '\r') --end;
  // A long line (a generated spec, a whole formula on one line) is shown as a window around the
  // caret, so that a message stays a few lines whatever the input.
  constexpr std::size_t kBefore = 60, kShown = 140;
  std::size_t from = begin, to = end;
  if (to - from > kShown) {
    from = off - begin > kBefore ? off - kBefore : begin;
    to = std::min(end, from + kShown);
  }
  const bool cut_left = from > begin, cut_right = to < end;
  const std::string_view shown = text.substr(from, to - from);
  os << "\n  " << (cut_left ? "..." : "") << shown << (cut_right ? "..." : "") << "\n  ";
  if (cut_left) os << "   ";
  for (std::size_t i = from; i < off && i < to; ++i) os << (text[i] == '\t' ? '\t' : ' ');
  os << '^';
  const std::size_t room = to > off ? to - off : 0;
  const int tail = std::min<int>(loc.length, static_cast<int>(room)) - 1;
  for (int i = 0; i < tail; ++i) os << '~';
  return os.str();
}

}  // namespace nadir::stl
