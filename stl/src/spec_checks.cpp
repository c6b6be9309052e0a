// Whole-tree checks of a parsed Spec (spec_checks.hpp).
#include "spec_checks.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <type_traits>
#include <variant>
#include <vector>

#include "nadir/stl/error.hpp"

namespace nadir::stl::detail {

const std::set<std::string_view>& reserved_names() {
  static const std::set<std::string_view> kNames = {"dt"};
  return kNames;
}

void apply_overrides(Spec& spec, const std::map<std::string, double>& overrides,
                     bool define_missing) {
  for (const auto& [name, value] : overrides) {
    if (!std::isfinite(value))
      throw InputError(spec.source_name + ": parameter override " + name + " = " +
                       std::to_string(value) + " is not a finite number");
    Param* p = nullptr;
    for (auto& q : spec.params)
      if (q.name == name) p = &q;
    if (!p) {
      if (!define_missing) {
        std::string known;
        for (const auto& q : spec.params) known += (known.empty() ? "" : ", ") + q.name;
        throw InputError(spec.source_name + ": no parameter named '" + name +
                         "' to override (parameters: " + (known.empty() ? "none" : known) + ")");
      }
      if (reserved_names().count(name))
        throw InputError("'" + name + "' is reserved (the built-in sample period) and cannot be set");
      Param np;
      np.name = name;
      np.value = value;
      np.overridden = true;
      spec.params.push_back(np);
      continue;
    }
    if (p->unit != TimeUnit::kSamples) {
      if (value < 0)
        throw InputError(spec.source_name + ": duration parameter " + name +
                         " cannot be negative (override " + std::to_string(value) + " s)");
      p->unit = TimeUnit::kSeconds;  // overrides of durations are in seconds
    }
    p->value = value;
    p->overridden = true;
  }
}

void recheck_windows(const Spec& spec) {
  auto resolve = [&](const Bound& b, double& v, TimeUnit& u) {
    if (b.param.empty()) {
      v = b.value;
      u = b.unit;
      return true;
    }
    const Param* p = spec.find_param(b.param);
    if (!p) return false;
    v = p->value;
    u = p->unit;
    return true;
  };
  auto fail = [&](const SourceLoc& loc, const std::string& msg) {
    throw InputError(format_error(spec.source_name, spec.source_text, loc, msg));
  };
  auto check = [&](const Bound& lo, const Bound& hi) {
    double a = 0, b = 0;
    TimeUnit ua = TimeUnit::kSamples, ub = TimeUnit::kSamples;
    const bool ra = resolve(lo, a, ua), rb = resolve(hi, b, ub);
    for (auto [ok, v, u, bd] : {std::tuple{ra, a, ua, &lo}, std::tuple{rb, b, ub, &hi}}) {
      if (!ok) continue;
      if (v < 0) fail(bd->loc, "negative window bound (parameter " + bd->param + ")");
      if (u == TimeUnit::kSamples && v != std::floor(v))
        fail(bd->loc, "window bound is not a whole number of samples (parameter " + bd->param + ")");
    }
    if (!ra || !rb) return;
    const bool ta = ua != TimeUnit::kSamples, tb = ub != TimeUnit::kSamples;
    if (ta != tb) return;
    if ((ta ? a * seconds_per(ua) : a) > (tb ? b * seconds_per(ub) : b))
      fail(lo.loc, "empty window: the lower bound exceeds the upper bound");
  };
  for (const auto& f : spec.formulas) {
    if (const auto* g = std::get_if<FAlways>(&f.node)) check(g->lo, g->hi);
    if (const auto* e = std::get_if<FEventually>(&f.node)) check(e->lo, e->hi);
    if (const auto* u = std::get_if<FUntil>(&f.node)) check(u->lo, u->hi);
  }
}

// Children always precede parents in the arenas, so one pass in index order gives every depth.
// Beside the depth (one level per node) the nesting is counted with a chain of one binary
// operator (a + b − c, p and q and r) as one level: when the depth is over the limit but the
// nesting is not, the message names the long chain instead of calling it nested.
void check_tree_depth(const Spec& spec) {
  std::vector<int> ed(spec.exprs.size(), 1), fd(spec.formulas.size(), 1);
  std::vector<int> en(spec.exprs.size(), 1), fn(spec.formulas.size(), 1);
  for (std::size_t i = 0; i < spec.exprs.size(); ++i) {
    int d = 0, nest = 0;
    std::visit(
        [&](const auto& n) {
          using T = std::decay_t<decltype(n)>;
          if constexpr (std::is_same_v<T, ENeg> || std::is_same_v<T, EAbs> ||
                        std::is_same_v<T, EFunction>) {
            d = ed[n.arg];
            nest = en[n.arg];
          }
          if constexpr (std::is_same_v<T, EBinary>) {
            d = std::max(ed[n.lhs], ed[n.rhs]);
            for (const int c : {n.lhs, n.rhs}) {
              const auto* b = std::get_if<EBinary>(&spec.exprs[c].node);
              // + and − (or * and /) chain alike: one precedence level, parsed in one loop
              const bool additive = n.op == '+' || n.op == '-';
              nest = std::max(nest, en[c] - (b && (b->op == '+' || b->op == '-') == additive ? 1 : 0));
            }
          }
        },
        spec.exprs[i].node);
    ed[i] = d + 1;
    en[i] = nest + 1;
  }
  for (std::size_t i = 0; i < spec.formulas.size(); ++i) {
    int d = 0, nest = 0;
    const auto chained = [&](int child) {  // a child of the same binary connective
      return spec.formulas[child].node.index() == spec.formulas[i].node.index() ? 1 : 0;
    };
    std::visit(
        [&](const auto& n) {
          using T = std::decay_t<decltype(n)>;
          if constexpr (std::is_same_v<T, FPredicate>) {
            d = std::max(ed[n.lhs], ed[n.rhs]);
            nest = std::max(en[n.lhs], en[n.rhs]);
          }
          if constexpr (std::is_same_v<T, FNot> || std::is_same_v<T, FAlways> ||
                        std::is_same_v<T, FEventually>) {
            d = fd[n.arg];
            nest = fn[n.arg];
          }
          if constexpr (std::is_same_v<T, FAnd> || std::is_same_v<T, FOr> ||
                        std::is_same_v<T, FImplies>) {
            d = std::max(fd[n.lhs], fd[n.rhs]);
            nest = std::max(fn[n.lhs] - chained(n.lhs), fn[n.rhs] - chained(n.rhs));
          }
          if constexpr (std::is_same_v<T, FUntil>) {
            d = std::max(fd[n.lhs], fd[n.rhs]);
            nest = std::max(fn[n.lhs], fn[n.rhs]);
          }
          if constexpr (std::is_same_v<T, FRef>) {
            d = fd[spec.named[n.named].root];
            nest = fn[spec.named[n.named].root];
          }
        },
        spec.formulas[i].node);
    fd[i] = d + 1;
    fn[i] = nest + 1;
    if (fd[i] > kMaxTreeDepth)
      throw InputError(format_error(
          spec.source_name, spec.source_text, spec.formulas[i].loc,
          fn[i] <= kMaxTreeDepth
              ? "formula too long: a chain of more than 1000 binary operators (such as a + b + … or "
                "p and q and …); nadir's formula tree keeps one level per operator and allows 1000 "
                "levels: write shorter chains (a long conjunction as named sub-formulas)"
              : "formula nested too deeply (more than 1000 levels)"));
  }
}

}  // namespace nadir::stl::detail
