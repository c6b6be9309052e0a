#pragma once
// The lexer of the spec language (internal to nadir::stl): text -> tokens with their source
// locations. Keywords, operators and their ASCII aliases (&&, ||, !, ->, =>), numbers with an
// optional time unit, `#` and `//` comments.
#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "nadir/stl/error.hpp"
#include "nadir/stl/spec.hpp"

namespace nadir::stl::detail {

enum class Tok {
  kEnd, kNumber, kIdent, kLParen, kRParen, kLBracket, kRBracket, kComma, kSemicolon, kAssign,
  kEquals, kLt, kLe, kGt, kGe, kPlus, kMinus, kStar, kSlash, kNot, kAnd, kOr, kImplies, kTrue,
  kFalse, kAlways, kEventually, kUntil, kAbs, kParam, kSpec
};

struct Token {
  Tok kind = Tok::kEnd;
  std::string_view text;
  double number = 0;
  TimeUnit unit = TimeUnit::kSamples;
  bool has_unit = false;
  SourceLoc loc;
};

/// "'text'" of a token, or "the end of the input".
std::string describe(const Token& t);

class Lexer {
 public:
  Lexer(std::string_view text, std::string_view name) : text_(text), name_(name) {
    line_starts_.push_back(0);
    for (std::size_t i = 0; i < text_.size(); ++i)
      if (text_[i] == '\n') line_starts_.push_back(i + 1);
  }

  std::vector<Token> run() {
    std::vector<Token> out;
    for (;;) {
      skip_space_and_comments();
      Token t = next();
      out.push_back(t);
      if (t.kind == Tok::kEnd) break;
    }
    return out;
  }

 private:
  [[noreturn]] void fail(std::size_t at, int len, const std::string& msg) const {
    throw InputError(format_error(name_, text_, loc(at, len), msg));
  }
  SourceLoc loc(std::size_t at, int len) const {
    SourceLoc l;
    l.offset = static_cast<int>(at);
    l.length = std::max(len, 1);
    // Line from the table of line starts (binary search), column in bytes from that start.
    const auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), at);
    const std::size_t line = static_cast<std::size_t>(it - line_starts_.begin());  // ≥ 1
    l.line = static_cast<int>(line);
    l.column = static_cast<int>(at - line_starts_[line - 1]) + 1;
    return l;
  }
  char peek(std::size_t ahead = 0) const {
    return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0';
  }
  static bool ident_start(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
  }
  static bool ident_char(char c) { return ident_start(c) || (c >= '0' && c <= '9'); }
  static bool digit(char c) { return c >= '0' && c <= '9'; }

  void skip_space_and_comments() {
    if (pos_ == 0 && text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // a UTF-8 byte-order mark
    for (;;) {
      while (pos_ < text_.size() &&
             (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' ||
              text_[pos_] == '\r' || text_[pos_] == '\f' || text_[pos_] == '\v'))
        ++pos_;
      if (peek() == '#' || (peek() == '/' && peek(1) == '/')) {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
        continue;
      }
      break;
    }
  }

  Token make(Tok kind, std::size_t start) const {
    Token t;
    t.kind = kind;
    t.text = text_.substr(start, pos_ - start);
    t.loc = loc(start, static_cast<int>(pos_ - start));
    return t;
  }

  Token next();                     // one token at pos_ (after spaces and comments)
  Token number(std::size_t start);  // a number with its optional unit (ms, s, min)

  std::string_view text_;
  std::string_view name_;
  std::size_t pos_ = 0;
  std::vector<std::size_t> line_starts_;
};

}  // namespace nadir::stl::detail
