// Reading sim's JSON documents (json_reader.hpp).
#include "json_reader.hpp"

#include "nadir/core/text_input.hpp"
#include "nadir/sim/json_text.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

namespace nadir::sim::detail {

std::string describe(const json& v) {
  std::string d = v.dump();
  if (d.size() > 40) d = d.substr(0, 37) + "...";
  return std::string(v.type_name()) + " " + d;
}

std::string read_file(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(std::string("cannot read ") + what + " '" + path + "': " + std::strerror(errno));
  return core::read_text_input(in, path);
}

namespace {


// Line (1-based) of the n-th occurrence (n ≥ 1) of `key` written as an object key ("key" then
// optional blanks and ':', the opening quote not escaped) in `text`; 0 when not found (a key
// written with escapes). The parser callback sees no positions, so the line is found this way.
std::size_t line_of_key(std::string_view text, const std::string& key, long n) {
  const std::string quoted = "\"" + key + "\"";
  std::size_t from = 0;
  while (n > 0) {
    const std::size_t at = text.find(quoted, from);
    if (at == std::string_view::npos) return 0;
    from = at + 1;
    if (at > 0 && text[at - 1] == '\\') continue;
    std::size_t j = at + quoted.size();
    while (j < text.size() && (text[j] == ' ' || text[j] == '\t' || text[j] == '\n' || text[j] == '\r')) ++j;
    if (j >= text.size() || text[j] != ':') continue;
    if (--n == 0) return static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n')) + 1;
  }
  return 0;
}

/// Parses JSON refusing, while it parses, two things nlohmann accepts silently: a key repeated in
/// one object (nlohmann keeps the last value, so `"H": 10, "H": 0.5` would mean H = 0.5 without a
/// word) and nesting deeper than kMaxJsonDepth (10⁵ nested `[` must be an error, not a tree every
/// later reader walks). Both are caught by the parser callback, which sees every event; the JSON
/// path of the problem is rebuilt from a stack of open containers. J: json or ordered_json.
template <class J>
J parse_json_checked(std::string_view text, const std::string& source) {
  struct Level {
    bool object = false;
    long index = 0;       // arrays: position of the element being read
    std::string key;      // objects: key of the member being read
    std::set<std::string> keys;
  };
  std::vector<Level> open;
  std::map<std::string, long> seen;  // key events per key text so far (for the line of a repeat)
  auto path = [&](std::size_t levels) {
    std::string p;
    for (std::size_t i = 0; i < levels; ++i)
      p += "/" + (open[i].object ? open[i].key : std::to_string(open[i].index));
    return p.empty() ? std::string("/") : p;
  };
  auto element_done = [&] {
    if (!open.empty() && !open.back().object) ++open.back().index;
  };
  using Event = typename J::parse_event_t;
  const typename J::parser_callback_t cb = [&](int, Event event, J& parsed) {
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        if (open.size() >= kMaxJsonDepth)
          throw InputError(source + ": " + path(open.size()) + ": JSON nested deeper than " +
                           std::to_string(kMaxJsonDepth) + " levels; a case file needs 4");
        open.push_back(Level{event == Event::object_start, 0, {}, {}});
        break;
      case Event::key: {
        Level& top = open.back();
        top.key = parsed.template get<std::string>();
        const long nth = ++seen[top.key];
        if (!top.keys.insert(top.key).second) {
          const std::size_t line = line_of_key(text, top.key, nth);
          throw InputError(source + ": " + path(open.size()) + ": key \"" + top.key +
                           "\" appears twice in one object (" +
                           (line > 0 ? "again at line " + std::to_string(line) + "; " : std::string()) +
                           "the second value would silently replace the first); give each key once");
        }
        break;
      }
      case Event::object_end:
      case Event::array_end:
        open.pop_back();
        element_done();
        break;
      case Event::value: element_done(); break;
    }
    return true;
  };
  return J::parse(text.begin(), text.end(), cb);
}

template <class J>
J parse_text(std::string_view text, const std::string& source) {
  try {
    return parse_json_checked<J>(text, source);
  } catch (const nlohmann::json::parse_error& e) {
    // Convert the byte offset into line:column so the message points at the token.
    std::size_t line = 1, col = 1;
    const std::size_t upto = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    for (std::size_t i = 0; i < upto; ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string what = e.what();
    // nlohmann's text reads "[json.exception.parse_error.101] parse error at line L, column C: …"
    if (const auto p = what.find(": "); p != std::string::npos && what.find("parse error") != std::string::npos)
      what = what.substr(p + 2);
    throw InputError(source + ":" + std::to_string(line) + ":" + std::to_string(col) +
                     ": JSON syntax error: " + what);
  } catch (const nlohmann::json::exception& e) {
    // Not a syntax error but still unreadable, e.g. out_of_range.406 for a number such as 1e400
    // that overflows a double (nlohmann gives no position for these).
    throw InputError(source + ": JSON value cannot be read: " + e.what());
  }
}

}  // namespace

json parse_json_text(std::string_view text, const std::string& source) { return parse_text<json>(text, source); }

}  // namespace nadir::sim::detail

namespace nadir::sim {

nlohmann::ordered_json parse_checked_json(std::string_view text, const std::string& source) {
  return detail::parse_text<nlohmann::ordered_json>(text, source);
}

}  // namespace nadir::sim
