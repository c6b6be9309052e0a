// The lexer of the spec language (lexer.hpp).
#include "lexer.hpp"

#include <charconv>
#include <cmath>
#include <string>
#include <utility>

namespace nadir::stl::detail {

std::string describe(const Token& t) {
  if (t.kind == Tok::kEnd) return "the end of the input";
  return "'" + std::string(t.text) + "'";
}

Token Lexer::next() {
  const std::size_t start = pos_;
  if (pos_ >= text_.size()) {
    Token t;
    t.kind = Tok::kEnd;
    t.loc = loc(text_.size(), 1);
    return t;
  }
  const char c = text_[pos_];
  if (digit(c) || (c == '.' && digit(peek(1)))) return number(start);
  if (ident_start(c)) {
    while (pos_ < text_.size() && ident_char(text_[pos_])) ++pos_;
    Token t = make(Tok::kIdent, start);
    static const std::pair<std::string_view, Tok> kKeywords[] = {
        {"not", Tok::kNot},           {"and", Tok::kAnd},     {"or", Tok::kOr},
        {"implies", Tok::kImplies},   {"true", Tok::kTrue},   {"false", Tok::kFalse},
        {"always", Tok::kAlways},     {"eventually", Tok::kEventually},
        {"until", Tok::kUntil},       {"abs", Tok::kAbs},     {"param", Tok::kParam},
        {"spec", Tok::kSpec}};
    for (const auto& [word, kind] : kKeywords)
      if (t.text == word) t.kind = kind;
    return t;
  }
  if (static_cast<unsigned char>(c) >= 0x80)
    fail(start, 1, "unexpected non-ASCII character (write <=, >=, not, and, or in ASCII)");
  ++pos_;
  switch (c) {
    case '(': return make(Tok::kLParen, start);
    case ')': return make(Tok::kRParen, start);
    case '[': return make(Tok::kLBracket, start);
    case ']': return make(Tok::kRBracket, start);
    case ',': return make(Tok::kComma, start);
    case ';': return make(Tok::kSemicolon, start);
    case '+': return make(Tok::kPlus, start);
    case '*': return make(Tok::kStar, start);
    case '/': return make(Tok::kSlash, start);
    case '-':
      if (peek() == '>') {
        ++pos_;
        return make(Tok::kImplies, start);
      }
      return make(Tok::kMinus, start);
    case ':':
      if (peek() == '=') {
        ++pos_;
        return make(Tok::kAssign, start);
      }
      fail(start, 1, "unexpected ':' (a named sub-formula is written NAME := formula)");
    case '=':
      if (peek() == '=') fail(start, 2, "'==' is not a predicate: use <=, >=, < or >");
      if (peek() == '>') {
        ++pos_;
        return make(Tok::kImplies, start);
      }
      return make(Tok::kEquals, start);
    case '<':
      if (peek() == '=') {
        ++pos_;
        return make(Tok::kLe, start);
      }
      return make(Tok::kLt, start);
    case '>':
      if (peek() == '=') {
        ++pos_;
        return make(Tok::kGe, start);
      }
      return make(Tok::kGt, start);
    case '!':
      if (peek() == '=') fail(start, 2, "'!=' is not a predicate: use <=, >=, < or >");
      return make(Tok::kNot, start);
    case '&':
      if (peek() == '&') ++pos_;
      return make(Tok::kAnd, start);
    case '|':
      if (peek() == '|') ++pos_;
      return make(Tok::kOr, start);
    default: break;
  }
  fail(start, 1, std::string("unexpected character '") + c + "'");
}

Token Lexer::number(std::size_t start) {
  while (digit(peek())) ++pos_;
  if (peek() == '.') {
    ++pos_;
    while (digit(peek())) ++pos_;
  }
  if ((peek() == 'e' || peek() == 'E') &&
      (digit(peek(1)) || ((peek(1) == '+' || peek(1) == '-') && digit(peek(2))))) {
    pos_ += 2;
    while (digit(peek())) ++pos_;
  }
  const std::size_t num_end = pos_;
  Token t = make(Tok::kNumber, start);
  const char* first = text_.data() + start;
  const char* last = text_.data() + num_end;
  auto [ptr, ec] = std::from_chars(first, last, t.number);
  if (ec == std::errc::result_out_of_range || (ec == std::errc() && !std::isfinite(t.number)))
    fail(start, static_cast<int>(num_end - start), "number out of range");
  if (ec != std::errc() || ptr != last)
    fail(start, static_cast<int>(num_end - start), "malformed number");
  if (ident_start(peek())) {
    const std::size_t u0 = pos_;
    while (ident_char(peek())) ++pos_;
    const std::string_view u = text_.substr(u0, pos_ - u0);
    if (u == "ms") {
      t.unit = TimeUnit::kMilliseconds;
    } else if (u == "s") {
      t.unit = TimeUnit::kSeconds;
    } else if (u == "min") {
      t.unit = TimeUnit::kMinutes;
    } else {
      fail(u0, static_cast<int>(pos_ - u0),
           "unknown unit '" + std::string(u) + "' after a number: units are ms, s and min");
    }
    t.has_unit = true;
    t.text = text_.substr(start, pos_ - start);
    t.loc = loc(start, static_cast<int>(pos_ - start));
  }
  return t;
}

}  // namespace nadir::stl::detail
