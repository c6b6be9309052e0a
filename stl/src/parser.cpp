// Recursive-descent parser of the spec language (grammar in docs/stl.md) and the entry points
// parse_spec, parse_formula and load_spec. Tokens come from lexer.hpp; the checks that need the
// whole tree or the overrides are in spec_checks.hpp.
//
// Precedence, loosest first: implies (right-assoc) < or < and < until (not chainable) <
// not / always / eventually (prefix) < comparison (at most two, chained as a conjunction) <
// + − < * / < unary − < primary. A parenthesis may hold either a formula or an arithmetic
// expression, so each level returns an Item that is one or the other and is checked only when an
// operator needs a specific kind; this gives precise errors without backtracking.
//
// Resources: chains of binary operators are parsed in loops; only nesting (parentheses, prefix
// operators, unary minus) recurses, and DepthGuard bounds it. Names are looked up in hash indexes.
// So time and stack are linear in the text and bounded by the nesting limit.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "lexer.hpp"
#include "nadir/core/text_input.hpp"
#include "nadir/stl/error.hpp"
#include "nadir/stl/spec.hpp"
#include "spec_checks.hpp"
#include "nadir/core/format.hpp"

namespace nadir::stl {

namespace {

using namespace detail;

// Source offsets are ints (SourceLoc): refuse texts that could overflow them, long before.
constexpr std::size_t kMaxSpecBytes = std::size_t{256} << 20;

void check_size(std::string_view text, std::string_view source_name) {
  if (text.size() > kMaxSpecBytes)
    throw InputError(std::string(source_name) + ": spec text of " + std::to_string(text.size()) +
                     " bytes is larger than the limit of 256 MiB");
}

// A parsed fragment: either a formula or an arithmetic expression (see the file comment).
struct Item {
  bool formula = false;
  int id = -1;
  SourceLoc loc;
};

SourceLoc span(const SourceLoc& a, const SourceLoc& b) {
  if (a.offset < 0) return b;
  if (b.offset < 0) return a;
  SourceLoc out = a;
  out.length = std::max(a.offset + a.length, b.offset + b.length) - a.offset;
  return out;
}

class Parser {
 public:
  Parser(std::string_view text, std::string_view name, Spec& spec)
      : text_(text), name_(name), spec_(spec) {
    toks_ = Lexer(text, name).run();
    for (std::size_t i = 0; i < spec_.params.size(); ++i)
      param_index_.emplace(spec_.params[i].name, static_cast<int>(i));
  }

  void parse_file() {
    bool have_spec = false;
    while (cur().kind != Tok::kEnd) {
      if (cur().kind == Tok::kSemicolon) {
        advance();
        continue;
      }
      if (cur().kind == Tok::kParam) {
        parse_param();
      } else if (cur().kind == Tok::kSpec) {
        const Token kw = advance();
        if (have_spec) fail(kw.loc, "a second `spec :=` line: a spec file has exactly one");
        expect(Tok::kAssign, "expected ':=' after 'spec'");
        spec_.root = parse_top();
        have_spec = true;
      } else if (cur().kind == Tok::kIdent && peek(1).kind == Tok::kAssign) {
        const Token nm = advance();
        advance();
        check_new_name(nm);
        if (have_spec)
          fail(nm.loc, "named sub-formula after `spec :=`: define sub-formulas before the spec");
        NamedFormula nf;
        nf.name = std::string(nm.text);
        nf.loc = nm.loc;
        nf.root = parse_top();
        // Indexed after its body: a sub-formula cannot refer to itself.
        named_index_.emplace(nf.name, static_cast<int>(spec_.named.size()));
        spec_.named.push_back(std::move(nf));
      } else if (cur().kind == Tok::kIdent && peek(1).kind == Tok::kEquals) {
        fail(peek(1).loc, "expected ':=' (named sub-formula) or `param " +
                              std::string(cur().text) + " = …` (parameter)");
      } else {
        fail(cur().loc, "expected a statement (`param NAME = VALUE`, `NAME := formula` or "
                        "`spec := formula`), found " + describe(cur()));
      }
    }
    if (!have_spec) {
      SourceLoc at = cur().loc;
      fail(at, "missing `spec := …`: a spec file must end with the requirement, e.g. "
               "`spec := nadir and steady`");
    }
  }

  void parse_single() {
    spec_.root = parse_top();
    if (cur().kind == Tok::kSemicolon) advance();
    if (cur().kind != Tok::kEnd) {
      if (cur().kind == Tok::kRParen)
        fail(cur().loc, "unbalanced parentheses: this ')' closes nothing");
      fail(cur().loc, "unexpected " + describe(cur()) + " after the end of the formula");
    }
  }

 private:
  const Token& cur() const { return toks_[pos_]; }
  const Token& peek(std::size_t k) const { return toks_[std::min(pos_ + k, toks_.size() - 1)]; }
  Token advance() {
    Token t = toks_[pos_];
    if (pos_ + 1 < toks_.size()) ++pos_;
    return t;
  }
  [[noreturn]] void fail(const SourceLoc& loc, const std::string& msg) const {
    throw InputError(format_error(name_, text_, loc, msg));
  }
  Token expect(Tok kind, const std::string& msg) {
    if (cur().kind != kind) fail(cur().loc, msg + ", found " + describe(cur()));
    return advance();
  }

  // Name look-ups go through hash indexes, so a spec with 10⁵ names parses in linear time.
  bool is_param(std::string_view name) const { return param_index_.count(std::string(name)) > 0; }
  int named_id(std::string_view name) const {
    const auto it = named_index_.find(std::string(name));
    return it == named_index_.end() ? -1 : it->second;
  }

  void check_new_name(const Token& nm) {
    if (reserved_names().count(nm.text))
      fail(nm.loc, "'" + std::string(nm.text) + "' is reserved (the built-in sample period)");
    if (is_param(nm.text))
      fail(nm.loc, "'" + std::string(nm.text) + "' is already a parameter");
    if (named_id(nm.text) >= 0)
      fail(nm.loc, "'" + std::string(nm.text) + "' is already a named sub-formula");
  }

  void parse_param() {
    advance();  // 'param'
    if (cur().kind != Tok::kIdent)
      fail(cur().loc, "expected a parameter name after 'param', found " + describe(cur()));
    const Token nm = advance();
    check_new_name(nm);
    expect(Tok::kEquals, "expected '=' after the parameter name");
    bool neg = false;
    SourceLoc vloc = cur().loc;
    if (cur().kind == Tok::kMinus) {
      neg = true;
      advance();
    }
    if (cur().kind != Tok::kNumber)
      fail(cur().loc, "expected a number for parameter '" + std::string(nm.text) + "', found " +
                          describe(cur()));
    const Token v = advance();
    vloc = span(vloc, v.loc);
    Param p;
    p.name = std::string(nm.text);
    p.value = neg ? -v.number : v.number;
    p.unit = v.has_unit ? v.unit : TimeUnit::kSamples;
    p.loc = nm.loc;
    if (v.has_unit && p.value < 0)
      fail(vloc, "a duration parameter cannot be negative");
    param_index_.emplace(p.name, static_cast<int>(spec_.params.size()));
    spec_.params.push_back(std::move(p));
    if (cur().kind == Tok::kSemicolon) advance();
  }

  int add_expr(Expr e) {
    spec_.exprs.push_back(std::move(e));
    return static_cast<int>(spec_.exprs.size()) - 1;
  }
  int add_formula(Formula f) {
    spec_.formulas.push_back(std::move(f));
    return static_cast<int>(spec_.formulas.size()) - 1;
  }

  // ---- conversions between the two kinds of Item ----
  int as_formula(const Item& it) {
    if (it.formula) return it.id;
    const Expr& e = spec_.exprs[static_cast<std::size_t>(it.id)];
    if (const auto* nm = std::get_if<EName>(&e.node)) {
      if (const int i = named_id(nm->name); i >= 0) {
        Formula f;
        f.node = FRef{i};
        f.loc = it.loc;
        return add_formula(std::move(f));
      }
      if (is_param(nm->name))
        fail(it.loc, "'" + nm->name + "' is a parameter, not a formula: compare it, e.g. `x <= " +
                         nm->name + "`");
      fail(it.loc, "'" + nm->name + "' is not a formula: compare it (`" + nm->name +
                       " >= 0`) or define `" + nm->name + " := …` above this line");
    }
    if (std::holds_alternative<EAbs>(e.node))
      fail(it.loc, "abs(…) is a number, not a formula: compare it, e.g. `abs(x) <= 1`");
    fail(it.loc, "expected a formula but found an arithmetic expression: add a comparison "
                 "(<, <=, >, >=)");
  }
  int as_expr(const Item& it) {
    if (!it.formula) return it.id;
    fail(it.loc, "a formula cannot be used as a number in arithmetic or a comparison");
  }
  bool is_abs(int expr) const {
    return std::holds_alternative<EAbs>(spec_.exprs[static_cast<std::size_t>(expr)].node);
  }
  void no_abs(int expr, const SourceLoc& loc) const {
    if (is_abs(expr))
      fail(loc, "abs(…) must be a whole side of a comparison, e.g. `abs(rocof) <= RoCoF_max`");
  }

  int parse_top() { return as_formula(parse_implies()); }

  // `a implies b implies c` is a implies (b implies c). Collected in a loop and folded from the
  // right, so a chain of any length costs no stack (only nesting does, and that is bounded).
  Item parse_implies() {
    std::vector<Item> items{parse_or()};
    while (cur().kind == Tok::kImplies) {
      advance();
      items.push_back(parse_or());
    }
    Item rhs = items.back();
    for (std::size_t i = items.size() - 1; i-- > 0;) {
      Formula f;
      f.node = FImplies{as_formula(items[i]), as_formula(rhs)};
      f.loc = span(items[i].loc, rhs.loc);
      rhs = {true, add_formula(std::move(f)), f.loc};
    }
    return rhs;
  }

  Item parse_or() {
    Item lhs = parse_and();
    while (cur().kind == Tok::kOr) {
      advance();
      Item rhs = parse_and();
      Formula f;
      f.node = FOr{as_formula(lhs), as_formula(rhs)};
      f.loc = span(lhs.loc, rhs.loc);
      lhs = {true, add_formula(std::move(f)), f.loc};
    }
    return lhs;
  }

  Item parse_and() {
    Item lhs = parse_until();
    while (cur().kind == Tok::kAnd) {
      advance();
      Item rhs = parse_until();
      Formula f;
      f.node = FAnd{as_formula(lhs), as_formula(rhs)};
      f.loc = span(lhs.loc, rhs.loc);
      lhs = {true, add_formula(std::move(f)), f.loc};
    }
    return lhs;
  }

  bool at_alias(std::string_view letter) const {
    return cur().kind == Tok::kIdent && cur().text == letter && peek(1).kind == Tok::kLBracket;
  }
  bool at_until() const { return cur().kind == Tok::kUntil || at_alias("U"); }

  Item parse_until() {
    Item lhs = parse_unary();
    if (!at_until()) return lhs;
    const Token op = advance();
    auto [lo, hi] = parse_window(op);
    Item rhs = parse_unary();
    Formula f;
    f.node = FUntil{std::move(lo), std::move(hi), as_formula(lhs), as_formula(rhs)};
    f.loc = span(lhs.loc, rhs.loc);
    if (at_until())
      fail(cur().loc, "chained `until` is ambiguous: add parentheses, e.g. `(a until[0,5] b) "
                      "until[0,5] c`");
    return {true, add_formula(std::move(f)), f.loc};
  }

  Bound parse_bound() {
    Bound b;
    SourceLoc at = cur().loc;
    bool neg = false;
    if (cur().kind == Tok::kMinus) {
      neg = true;
      advance();
    }
    if (cur().kind == Tok::kNumber) {
      const Token t = advance();
      b.value = neg ? -t.number : t.number;
      b.unit = t.has_unit ? t.unit : TimeUnit::kSamples;
      b.loc = span(at, t.loc);
    } else if (cur().kind == Tok::kIdent) {
      const Token t = advance();
      b.param = std::string(t.text);
      b.loc = span(at, t.loc);
      if (neg) fail(b.loc, "negative window bound: bounds are ≥ 0");
    } else if (cur().kind == Tok::kRBracket || cur().kind == Tok::kComma) {
      fail(cur().loc, "missing window bound: write e.g. [0s, 10s] or [0, 20]");
    } else {
      fail(cur().loc, "expected a window bound (a number, a duration such as 10s, or a "
                      "parameter), found " + describe(cur()));
    }
    return b;
  }

  std::pair<Bound, Bound> parse_window(const Token& op) {
    if (cur().kind != Tok::kLBracket)
      fail(cur().loc, "'" + std::string(op.text) + "' needs a bounded window, e.g. `" +
                          std::string(op.text) + "[0s, 10s]`");
    const Token open = advance();
    Bound lo = parse_bound();
    if (cur().kind != Tok::kComma)
      fail(cur().loc, "expected ',' between the window bounds, found " + describe(cur()));
    advance();
    Bound hi = parse_bound();
    if (cur().kind != Tok::kRBracket)
      fail(cur().loc, "expected ']' to close the window opened at " + std::to_string(open.loc.line) +
                          ":" + std::to_string(open.loc.column) + ", found " + describe(cur()));
    const Token close = advance();
    check_window(lo, hi, span(open.loc, close.loc));
    return {std::move(lo), std::move(hi)};
  }

  // Resolves a bound to (value, unit) with the parameters known so far; returns false when the
  // parameter is not (yet) declared — then the compiler reports it.
  bool resolve(const Bound& b, double& value, TimeUnit& unit) const {
    if (b.param.empty()) {
      value = b.value;
      unit = b.unit;
      return true;
    }
    const auto it = param_index_.find(b.param);
    if (it == param_index_.end()) return false;
    const Param& p = spec_.params[static_cast<std::size_t>(it->second)];
    value = p.value;
    unit = p.unit;
    return true;
  }

  void check_bound(const Bound& b) const {
    double v = 0;
    TimeUnit u = TimeUnit::kSamples;
    if (!resolve(b, v, u)) return;
    if (v < 0) fail(b.loc, "negative window bound " + fmt(v) + ": bounds are ≥ 0");
    if (u == TimeUnit::kSamples && v != std::floor(v))
      fail(b.loc, "window bound " + fmt(v) + " is not a whole number of samples: write an "
                  "integer, or a duration with a unit (ms, s, min)");
  }

  void check_window(const Bound& lo, const Bound& hi, const SourceLoc& where) const {
    check_bound(lo);
    check_bound(hi);
    double a = 0, b = 0;
    TimeUnit ua = TimeUnit::kSamples, ub = TimeUnit::kSamples;
    if (!resolve(lo, a, ua) || !resolve(hi, b, ub)) return;
    const bool ta = ua != TimeUnit::kSamples, tb = ub != TimeUnit::kSamples;
    if (ta != tb) return;  // samples vs seconds: compared once dt is known (compile)
    const double sa = ta ? a * seconds_per(ua) : a, sb = tb ? b * seconds_per(ub) : b;
    if (sa > sb)
      fail(where, "empty window: the lower bound exceeds the upper bound (write [a, b] with a ≤ b)");
  }

  static std::string fmt(double v) { return core::shortest(v); }

  // Bounds the recursion of the parser itself (the tree depth is checked after parsing).
  struct DepthGuard {
    Parser& p;
    explicit DepthGuard(Parser& parser) : p(parser) {
      if (++p.depth_ > kMaxDepth) p.fail(p.cur().loc, "formula nested too deeply (limit 200)");
    }
    ~DepthGuard() { --p.depth_; }
  };

  Item parse_unary() {
    DepthGuard guard(*this);
    const Token& t = cur();
    if (t.kind == Tok::kNot) {
      const Token op = advance();
      Item arg = parse_unary();
      Formula f;
      f.node = FNot{as_formula(arg)};
      f.loc = span(op.loc, arg.loc);
      return {true, add_formula(std::move(f)), f.loc};
    }
    const bool always = t.kind == Tok::kAlways || at_alias("G");
    const bool eventually = t.kind == Tok::kEventually || at_alias("F");
    if (always || eventually) {
      const Token op = advance();
      auto [lo, hi] = parse_window(op);
      Item arg = parse_unary();
      Formula f;
      if (always) {
        f.node = FAlways{std::move(lo), std::move(hi), as_formula(arg)};
      } else {
        f.node = FEventually{std::move(lo), std::move(hi), as_formula(arg)};
      }
      f.loc = span(op.loc, arg.loc);
      return {true, add_formula(std::move(f)), f.loc};
    }
    return parse_comparison();
  }

  static bool is_rel(Tok k) {
    return k == Tok::kLt || k == Tok::kLe || k == Tok::kGt || k == Tok::kGe;
  }
  static Relation rel_of(Tok k) {
    switch (k) {
      case Tok::kLt: return Relation::kLess;
      case Tok::kLe: return Relation::kLessEqual;
      case Tok::kGt: return Relation::kGreater;
      default: return Relation::kGreaterEqual;
    }
  }

  int make_predicate(const Item& lhs, Relation rel, const Item& rhs) {
    const int l = as_expr(lhs), r = as_expr(rhs);
    if (is_abs(l) && is_abs(r))
      fail(rhs.loc, "abs(…) on both sides is not affine: keep abs on one side only");
    Formula f;
    f.node = FPredicate{l, rel, r};
    f.loc = span(lhs.loc, rhs.loc);
    return add_formula(std::move(f));
  }

  Item parse_comparison() {
    Item lhs = parse_arith();
    if (!is_rel(cur().kind)) return lhs;
    const Relation r1 = rel_of(advance().kind);
    Item mid = parse_arith();
    const int p1 = make_predicate(lhs, r1, mid);
    if (!is_rel(cur().kind)) return {true, p1, span(lhs.loc, mid.loc)};
    // a <= e <= b: the conjunction of the two comparisons.
    const Relation r2 = rel_of(advance().kind);
    Item rhs = parse_arith();
    const int p2 = make_predicate(mid, r2, rhs);
    if (is_rel(cur().kind))
      fail(cur().loc, "at most two comparisons can be chained (a <= e <= b)");
    Formula f;
    f.node = FAnd{p1, p2};
    f.loc = span(lhs.loc, rhs.loc);
    return {true, add_formula(std::move(f)), f.loc};
  }

  Item binary(char op, const Item& lhs, const Item& rhs) {
    const int l = as_expr(lhs), r = as_expr(rhs);
    no_abs(l, lhs.loc);
    no_abs(r, rhs.loc);
    Expr e;
    e.node = EBinary{op, l, r};
    e.loc = span(lhs.loc, rhs.loc);
    return {false, add_expr(std::move(e)), e.loc};
  }

  Item parse_arith() {
    Item lhs = parse_term();
    while (cur().kind == Tok::kPlus || cur().kind == Tok::kMinus) {
      const char op = advance().kind == Tok::kPlus ? '+' : '-';
      Item rhs = parse_term();
      lhs = binary(op, lhs, rhs);
    }
    return lhs;
  }

  Item parse_term() {
    Item lhs = parse_factor();
    while (cur().kind == Tok::kStar || cur().kind == Tok::kSlash) {
      const char op = advance().kind == Tok::kStar ? '*' : '/';
      Item rhs = parse_factor();
      lhs = binary(op, lhs, rhs);
    }
    return lhs;
  }

  Item parse_factor() {
    DepthGuard guard(*this);
    if (cur().kind == Tok::kMinus) {
      const Token minus = advance();
      if (cur().kind == Tok::kNumber && !cur().has_unit) {
        // A literal negative number is one node, so `-0.25` prints and re-parses as itself.
        const Token num = advance();
        Expr e;
        e.node = ENumber{-num.number};
        e.loc = span(minus.loc, num.loc);
        return {false, add_expr(std::move(e)), e.loc};
      }
      Item arg = parse_factor();
      const int a = as_expr(arg);
      no_abs(a, arg.loc);
      Expr e;
      e.node = ENeg{a};
      e.loc = span(minus.loc, arg.loc);
      return {false, add_expr(std::move(e)), e.loc};
    }
    return parse_primary();
  }

  Item parse_primary() {
    const Token t = cur();
    switch (t.kind) {
      case Tok::kNumber: {
        advance();
        if (t.has_unit)
          fail(t.loc, "a duration (" + std::string(t.text) + ") is only allowed in a window bound "
                      "or a param line; in a predicate write a plain number (or use dt)");
        Expr e;
        e.node = ENumber{t.number};
        e.loc = t.loc;
        return {false, add_expr(std::move(e)), t.loc};
      }
      case Tok::kIdent: {
        if ((t.text == "G" || t.text == "F" || t.text == "U") && peek(1).kind == Tok::kLBracket)
          fail(t.loc, "a temporal operator cannot appear inside arithmetic: parenthesise it");
        if ((t.text == "past" || t.text == "rocof_window") && peek(1).kind == Tok::kLParen)
          return parse_function();
        advance();
        Expr e;
        e.node = EName{std::string(t.text)};
        e.loc = t.loc;
        return {false, add_expr(std::move(e)), t.loc};
      }
      case Tok::kTrue:
      case Tok::kFalse: {
        advance();
        Formula f;
        f.node = FConst{t.kind == Tok::kTrue};
        f.loc = t.loc;
        return {true, add_formula(std::move(f)), t.loc};
      }
      case Tok::kAbs: {
        advance();
        const Token open = expect(Tok::kLParen, "expected '(' after 'abs'");
        Item arg = parse_arith();
        const int a = as_expr(arg);
        if (is_abs(a)) fail(arg.loc, "abs(abs(…)) is redundant: write abs(…) once");
        if (cur().kind != Tok::kRParen)
          fail(cur().loc, "unbalanced parentheses: expected ')' to close the '(' at " +
                              std::to_string(open.loc.line) + ":" + std::to_string(open.loc.column) +
                              ", found " + describe(cur()));
        const Token close = advance();
        Expr e;
        e.node = EAbs{a};
        e.loc = span(t.loc, close.loc);
        return {false, add_expr(std::move(e)), e.loc};
      }
      case Tok::kLParen: {
        const Token open = advance();
        Item inner = parse_implies();
        if (cur().kind != Tok::kRParen)
          fail(cur().loc, "unbalanced parentheses: expected ')' to close the '(' at " +
                              std::to_string(open.loc.line) + ":" + std::to_string(open.loc.column) +
                              ", found " + describe(cur()));
        const Token close = advance();
        inner.loc = span(open.loc, close.loc);
        return inner;
      }
      case Tok::kRParen:
        fail(t.loc, "unbalanced parentheses: this ')' closes nothing (or an operand is missing)");
      case Tok::kEnd:
        fail(t.loc, "unexpected end of input: a formula or an expression is missing");
      default:
        fail(t.loc, "expected a formula or an expression, found " + describe(t));
    }
  }

  // past(e, W) and rocof_window(e[, W]): a function of an expression over time. Like G/F/U,
  // the names are functions only when '(' follows, so a signal may still be called `past`.
  Item parse_function() {
    const Token t = advance();
    const bool rocof = t.text == "rocof_window";
    const Token open = expect(Tok::kLParen, "expected '(' after '" + std::string(t.text) + "'");
    Item arg = parse_arith();
    const int a = as_expr(arg);
    no_abs(a, arg.loc);
    Bound w;
    if (cur().kind == Tok::kComma) {
      advance();
      w = parse_bound();
      check_bound(w);
    } else if (rocof) {
      w.value = 500;  // the window GB, IE/NI and ENTSO-E's 2 Hz/s limit measure RoCoF over
      w.unit = TimeUnit::kMilliseconds;
    } else {
      fail(cur().loc, "past(e, W) needs its window W, e.g. `past(f, 500ms)`, found " + describe(cur()));
    }
    if (cur().kind != Tok::kRParen)
      fail(cur().loc, "expected ')' to close " + std::string(t.text) + "( at " +
                          std::to_string(open.loc.line) + ":" + std::to_string(open.loc.column) +
                          ", found " + describe(cur()));
    const Token close = advance();
    double v = 0;
    TimeUnit u = TimeUnit::kSamples;
    if (rocof && resolve(w, v, u) && v == 0)
      fail(w.loc, "rocof_window needs a window longer than zero (e.g. 500ms)");
    Expr e;
    e.node = EFunction{rocof ? ExprFunction::kRocofWindow : ExprFunction::kPast, a, std::move(w)};
    e.loc = span(t.loc, close.loc);
    return {false, add_expr(std::move(e)), e.loc};
  }

  static constexpr int kMaxDepth = 200;
  int depth_ = 0;
  std::string_view text_;
  std::string_view name_;
  Spec& spec_;
  std::vector<Token> toks_;
  std::size_t pos_ = 0;
  std::unordered_map<std::string, int> param_index_;  // parameter name -> index in spec_.params
  std::unordered_map<std::string, int> named_index_;  // sub-formula name -> index in spec_.named
};

}  // namespace

Spec parse_spec(std::string_view text, std::string_view source_name,
                const std::map<std::string, double>& param_overrides) {
  check_size(text, source_name);
  Spec spec;
  spec.source_name = std::string(source_name);
  spec.source_text = std::string(text);
  Parser(spec.source_text, spec.source_name, spec).parse_file();
  check_tree_depth(spec);
  apply_overrides(spec, param_overrides, false);
  if (!param_overrides.empty()) recheck_windows(spec);
  return spec;
}

Spec parse_formula(std::string_view formula, const std::map<std::string, double>& overrides) {
  check_size(formula, "<formula>");
  Spec spec;
  spec.source_name = "<formula>";
  spec.source_text = std::string(formula);
  // The overrides are the parameters of a bare formula: declare them before parsing so that
  // bounds written as parameters are checked with their values.
  apply_overrides(spec, overrides, true);
  Parser(spec.source_text, spec.source_name, spec).parse_single();
  check_tree_depth(spec);
  recheck_windows(spec);
  return spec;
}

Spec load_spec(std::string_view name_or_path, const std::map<std::string, double>& overrides) {
  for (const auto& name : preset_names())
    if (name == name_or_path) return parse_spec(preset_text(name), name, overrides);
  std::ifstream in{std::string(name_or_path), std::ios::binary};
  if (!in) {
    std::string names;
    for (const auto& n : preset_names()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("no preset or readable spec file named '" + std::string(name_or_path) +
                     "' (presets: " + names + ")");
  }
  return parse_spec(core::read_text_input(in, name_or_path, kMaxSpecBytes), name_or_path, overrides);
}

}  // namespace nadir::stl
