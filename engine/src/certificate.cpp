// Certified lower bounds on the robust μ (worst.hpp, docs/worst-case.md).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include <tbb/parallel_for.h>

#include "nadir/core/error.hpp"
#include "nadir/core/format.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/engine/worst.hpp"
#include "nadir/sim/impulse.hpp"
#include "worst_internal.hpp"

namespace nadir::engine {

const char* to_string(CertificateModel model) { return model == CertificateModel::kLinear ? "linear" : "lure"; }

CertificateModel certificate_model_from_string(std::string_view text) {
  if (text == "linear") return CertificateModel::kLinear;
  if (text == "lure") return CertificateModel::kLure;
  throw InputError("certificate model '" + std::string(text) + "' is not known: use 'linear' or 'lure'");
}

const char* to_string(CertificateStatus status) {
  switch (status) {
    case CertificateStatus::kOk: return "ok";
    case CertificateStatus::kNotBinding: return "not_binding";
    case CertificateStatus::kInfeasibleAtZero: return "infeasible_at_zero";
  }
  return "?";
}

void CertificateOptions::validate() const {
  // Values as an ostream prints them (6 significant digits).
  auto req = [](bool ok, const char* field, double v, const char* rule) {
    require(ok, std::string("CertificateOptions.") + field, core::significant(v), rule);
  };
  req(zbar_max >= 0.0 && std::isfinite(zbar_max), "zbar_max", zbar_max, "must be ≥ 0 rad (0 = the spec's zbar)");
  req(zbar_grid >= 1, "zbar_grid", zbar_grid, "needs at least one grid point (e.g. 32)");
  req(zbar_refine >= 0, "zbar_refine", zbar_refine, "must be ≥ 0 (0 = grid only)");
  req(mu_max > 0.0 && std::isfinite(mu_max), "mu_max", mu_max, "the search cap must be a positive number of p.u.");
  req(rel_tol > 0.0 && rel_tol < 1e-2, "rel_tol", rel_tol, "must lie in (0, 0.01), e.g. 1e-12");
  req(checkpoints >= 1, "checkpoints", checkpoints, "must be ≥ 1 (e.g. 2048)");
  req(safety >= 0.0 && safety < 1e-3, "safety", safety, "must lie in [0, 1e-3), e.g. 1e-9");
}

namespace {

using detail::DagEval;
using detail::Functional;
using detail::Tagged;
using detail::TermSet;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Index of the first checkpoint ≥ k: checkpoints are klo + (j+1)S − 1 and finally khi.
std::size_t cp_index(const Functional& F, long k) {
  const auto& c = F.bounds.checkpoints;
  if (c.size() == 1) return 0;
  const long S = c[0] - F.klo + 1;
  return std::min(static_cast<std::size_t>((k - F.klo) / S), c.size() - 1);
}

struct Certifier {
  const Problem& pb;
  const CertificateOptions& opt;
  stl::ProgramView view;
  DagEval dag;
  TermSet ts;
  detail::TagCodec codec;
  double eps;
  long N;

  Certifier(const Problem& p, const CertificateOptions& o)
      : pb(p), opt(o), view(stl::view(*p.program)), dag(view, p.steps), ts(detail::build_terms(p, dag, o.checkpoints, o.stop)),
        eps(p.options.eps), N(p.steps) {
    codec.nodes = static_cast<long>(view.nodes.size());
    codec.subs = ts.max_terms;
  }

  // β_F at every checkpoint: Σ_ℓ c_ℓ Γ_{F,ℓ} (empty c: the linear model, β = 0).
  std::vector<std::vector<double>> betas(const std::vector<double>& c) const {
    std::vector<std::vector<double>> b(ts.functionals.size());
    if (c.empty()) return b;
    for (std::size_t j = 0; j < ts.functionals.size(); ++j) {
      const auto& B = ts.functionals[j].bounds;
      b[j].assign(B.checkpoints.size(), 0.0);
      for (std::size_t q = 0; q < B.checkpoints.size(); ++q) {
        double s = 0.0;
        for (int l = 0; l < B.lines; ++l) s += c[static_cast<std::size_t>(l)] * B.gamma_v[q * static_cast<std::size_t>(B.lines) + static_cast<std::size_t>(l)];
        b[j][q] = s;
      }
    }
    return b;
  }

  // Lower bound of one term at predicate sample k (representation sample kr).
  double term_lb(const detail::Term& t, long kr, double mu, const std::vector<std::vector<double>>& beta) const {
    if (t.functional < 0) return t.c0;
    const Functional& F = ts.functionals[static_cast<std::size_t>(t.functional)];
    const double g = F.bounds.gamma_u[static_cast<std::size_t>(kr - F.klo)];
    const double b = beta.empty() || beta[static_cast<std::size_t>(t.functional)].empty()
                         ? 0.0 : beta[static_cast<std::size_t>(t.functional)][cp_index(F, kr)];
    // μ·0 must stay 0 (never ∞·0): gains are finite.
    return t.c0 - std::fabs(t.mult) * (mu * g + b);
  }

  // Lower bound of ρ(Ψ, 0) at μ with provenance (tag, instance).
  std::pair<Tagged, int> lower_bound(double mu, const std::vector<std::vector<double>>& beta) const {
    Tagged best{kInf, -1};
    int best_g = 0;
    for (int g = 0; g < ts.instances; ++g) {
      const Tagged r = dag.run([&](int node, long lo, long hi, Tagged* out) {
        const detail::PredTerms& pt = ts.terms[static_cast<std::size_t>(node)][static_cast<std::size_t>(g)];
        for (long k = lo; k <= hi; ++k) {
          if ((k & 4095) == 0) core::throw_if_stopped(opt.stop);
          const bool end = pt.use_end && k == N;
          const auto& list = end ? pt.end : pt.main;
          const long kr = end ? N - 1 : k;
          Tagged v{kInf, -1};
          for (std::size_t s = 0; s < list.size(); ++s) {
            const double x = term_lb(list[s], kr, mu, beta);
            if (x < v.v) v = Tagged{x, codec.pack(k, node, static_cast<int>(end ? pt.main.size() + s : s))};
          }
          out[k - lo] = v;
        }
      });
      if (r.v < best.v || (g == 0)) {
        if (g == 0 || r.v < best.v) {
          best = r;
          best_g = g;
        }
      }
    }
    return {best, best_g};
  }

  // min-only specs: ρ ≥ ε ⇔ every term c0 − |mult|(μγ + β) ≥ ε, a closed form in μ.
  struct Closed {
    double mu = kInf;
    std::int64_t tag = -1;
    int g = 0;
  };
  Closed closed_form(const std::vector<std::vector<double>>& beta) const {
    const std::size_t n = ts.terms.size();
    std::vector<Closed> per(n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
      if (ts.terms[i].empty()) return;
      Closed c;
      const long lo = dag.lo(static_cast<int>(i)), hi = dag.hi(static_cast<int>(i));
      for (int g = 0; g < ts.instances; ++g) {
        const detail::PredTerms& pt = ts.terms[i][static_cast<std::size_t>(g)];
        for (long k = lo; k <= hi; ++k) {
          if ((k & 4095) == 0) core::throw_if_stopped(opt.stop);
          const bool end = pt.use_end && k == N;
          const auto& list = end ? pt.end : pt.main;
          const long kr = end ? N - 1 : k;
          for (std::size_t s = 0; s < list.size(); ++s) {
            const detail::Term& t = list[s];
            double num = t.c0 - eps, den = 0.0;
            if (t.functional >= 0) {
              const Functional& F = ts.functionals[static_cast<std::size_t>(t.functional)];
              den = std::fabs(t.mult) * F.bounds.gamma_u[static_cast<std::size_t>(kr - F.klo)];
              if (!beta.empty() && !beta[static_cast<std::size_t>(t.functional)].empty())
                num -= std::fabs(t.mult) * beta[static_cast<std::size_t>(t.functional)][cp_index(F, kr)];
            }
            double mu = kInf;
            if (num < 0.0) mu = 0.0;
            else if (den > 0.0) mu = num / den;
            if (mu < c.mu) {
              c.mu = mu;
              c.tag = codec.pack(k, static_cast<int>(i), static_cast<int>(end ? pt.main.size() + s : s));
              c.g = g;
            }
          }
        }
      }
      per[i] = c;
    });
    Closed best;
    for (const Closed& c : per)
      if (c.mu < best.mu) best = c;
    return best;
  }

  // Largest μ ≤ cap with LB(μ) ≥ ε (LB is non-increasing in μ), and its binding tag.
  Closed spec_mu(const std::vector<std::vector<double>>& beta, double cap) const {
    if (dag.min_only()) {
      Closed c = closed_form(beta);
      return c;
    }
    auto [at0, g0] = lower_bound(0.0, beta);
    if (at0.v < eps) return Closed{0.0, at0.tag, g0};
    double lo = 0.0, hi = cap;
    auto [atc, gc] = lower_bound(cap, beta);
    if (atc.v >= eps) return Closed{kInf, atc.tag, gc};
    while (hi - lo > opt.rel_tol * hi) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      if (lower_bound(mid, beta).first.v >= eps) lo = mid;
      else hi = mid;
    }
    auto [b, gb] = lower_bound(hi, beta);  // the binding just above the bound
    return Closed{lo, b.tag, gb};
  }

  WorstBinding binding_of(std::int64_t tag, int g) const {
    WorstBinding b;
    if (tag < 0) return b;
    long k = 0;
    int node = 0, sub = 0;
    codec.unpack(tag, k, node, sub);
    const auto& nd = view.nodes[static_cast<std::size_t>(node)];
    const auto& vp = view.preds[static_cast<std::size_t>(nd.pred)];
    const detail::PredForm pf = detail::pred_form(vp, view.signal_names);
    const detail::Term& t = detail::term_of(ts, node, g, sub);
    b.kind = BindingKind::kPredicate;
    const int ow = dag.owner(node);
    b.subformula = ow >= 0 ? view.named_names[static_cast<std::size_t>(ow)] : "spec";
    b.predicate = detail::predicate_text(vp, view.signal_names);
    b.generator = (pf.af != 0.0 || pf.ar != 0.0) ? g : -1;
    b.line = t.line;
    b.sample = k;
    b.time = static_cast<double>(k) * pb.dt;
    return b;
  }
};

}  // namespace

CertificateSummary certify(const Problem& pb, const CertificateOptions& opt) {
  opt.validate();
  Certifier C(pb, opt);
  const sim::LureModel& md = pb.build.model;
  CertificateSummary s;
  s.model = opt.model;
  s.functionals = static_cast<long>(C.ts.functionals.size());
  s.strengthened = C.dag.strengthened();
  for (const auto& x : C.ts.strengthened) s.strengthened.push_back(x);
  for (std::size_t i = 0; i < C.ts.terms.size(); ++i)
    if (!C.ts.terms[i].empty()) s.samples += (C.dag.hi(static_cast<int>(i)) - C.dag.lo(static_cast<int>(i)) + 1);
  s.exact = opt.model == CertificateModel::kLinear && s.strengthened.empty();

  // The undisturbed system: x ≡ 0, every term equals c0 and the bound is ρ itself.
  const std::vector<std::vector<double>> none;
  {
    auto [r0, g0] = C.lower_bound(0.0, none);
    if (r0.v < C.eps) {
      s.status = CertificateStatus::kInfeasibleAtZero;
      s.mu = 0.0;
      s.binding = C.binding_of(r0.tag, g0);
      return s;
    }
  }
  const double safety = 1.0 - opt.safety;
  auto finish = [&](double mu, WorstBinding b) {
    if (mu >= opt.mu_max) {
      s.status = CertificateStatus::kNotBinding;
      s.mu = opt.mu_max;
    } else {
      s.mu = mu * safety;
    }
    s.binding = std::move(b);
  };

  if (opt.model == CertificateModel::kLinear) {
    const auto c = C.spec_mu(none, opt.mu_max);
    finish(c.mu, C.binding_of(c.tag, c.g));
    return s;
  }

  // ---- Lur'e: sector bound c_ℓ(z̄') and small-gain consistency, searched over z̄'. ----
  double zmax = opt.zbar_max;
  if (zmax == 0.0) {
    const stl::Param* p = pb.spec.find_param("zbar");
    zmax = p ? p->value : std::numbers::pi / 2;
  }
  s.zbar_max = zmax;
  // Samples j whose |z_j| ≤ z̄' the terms rely on: v_j enters a term at representation sample k'
  // for j ≤ k' (feedthrough, r1 ≠ 0) or j ≤ k' − 1.
  long Kc = 0;
  for (const auto& F : C.ts.functionals) Kc = std::max(Kc, F.f.r1.cwiseAbs().maxCoeff() > 0 ? F.khi : F.khi - 1);
  Kc = std::max(Kc, 0L);
  const int L = md.lines;
  std::vector<double> zgain(static_cast<std::size_t>(L));            // max_k γ_u of z_ℓ over [0, Kc]
  std::vector<double> zv(static_cast<std::size_t>(L) * static_cast<std::size_t>(L));  // Γ_{zℓ,ℓ'}(Kc)
  {
    const sim::ImpulseOptions io = detail::impulse_options(pb, 1, opt.stop);
    tbb::parallel_for(0, L, [&](int l) {
      const sim::OutputFunctional f = detail::make_functional(md, pb.dt, -1, 0.0, 0.0, l, 1.0, false);
      const sim::ImpulseBounds b = sim::l1_bounds(md, io, f, 0, Kc);
      zgain[static_cast<std::size_t>(l)] = b.gamma_u_max;
      for (int q = 0; q < L; ++q) zv[static_cast<std::size_t>(l) * static_cast<std::size_t>(L) + static_cast<std::size_t>(q)] = b.gamma_v[static_cast<std::size_t>(q)];
    });
  }
  struct Eval {
    double zbar = 0.0, mu = 0.0, mu_cons = 0.0, mu_spec = 0.0;
    int cons_line = -1;
    std::int64_t tag = -1;
    int g = 0;
  };
  auto evaluate = [&](double zb) {
    Eval e;
    e.zbar = zb;
    std::vector<double> c(static_cast<std::size_t>(L));
    for (int l = 0; l < L; ++l) c[static_cast<std::size_t>(l)] = sim::sine_residual_bound(md.phi_star[l], zb);
    e.mu_cons = kInf;
    for (int l = 0; l < L; ++l) {
      double num = zb;
      for (int q = 0; q < L; ++q) num -= c[static_cast<std::size_t>(q)] * zv[static_cast<std::size_t>(l) * static_cast<std::size_t>(L) + static_cast<std::size_t>(q)];
      const double mu = num < 0.0 ? 0.0 : (zgain[static_cast<std::size_t>(l)] > 0.0 ? num / zgain[static_cast<std::size_t>(l)] : kInf);
      if (mu < e.mu_cons) {
        e.mu_cons = mu;
        e.cons_line = l;
      }
    }
    const auto sp = C.spec_mu(C.betas(c), std::min(opt.mu_max, e.mu_cons > 0 ? e.mu_cons : opt.mu_max));
    e.mu_spec = sp.mu;
    e.tag = sp.tag;
    e.g = sp.g;
    e.mu = std::min(e.mu_cons, e.mu_spec);
    return e;
  };
  Eval best;
  best.mu = -1.0;
  std::vector<Eval> grid;
  for (int i = 1; i <= opt.zbar_grid; ++i) {
    grid.push_back(evaluate(zmax * i / opt.zbar_grid));
    if (grid.back().mu > best.mu) best = grid.back();
  }
  // Golden-section refinement around the best grid point (every evaluated z̄' is a valid
  // certificate, so the refinement can only improve the reported one).
  {
    const double h = zmax / opt.zbar_grid;
    double a = std::max(best.zbar - h, 1e-3 * h), b = std::min(best.zbar + h, zmax);
    const double gr = (std::sqrt(5.0) - 1.0) / 2.0;
    double x1 = b - gr * (b - a), x2 = a + gr * (b - a);
    Eval e1 = evaluate(x1), e2 = evaluate(x2);
    for (int it = 0; it < opt.zbar_refine; ++it) {
      if (e1.mu > best.mu) best = e1;
      if (e2.mu > best.mu) best = e2;
      if (e1.mu >= e2.mu) {
        b = x2;
        x2 = x1;
        e2 = e1;
        x1 = b - gr * (b - a);
        e1 = evaluate(x1);
      } else {
        a = x1;
        x1 = x2;
        e1 = e2;
        x2 = a + gr * (b - a);
        e2 = evaluate(x2);
      }
    }
    if (e1.mu > best.mu) best = e1;
    if (e2.mu > best.mu) best = e2;
  }
  s.zbar = best.zbar;
  s.sector.resize(static_cast<std::size_t>(L));
  for (int l = 0; l < L; ++l) s.sector[static_cast<std::size_t>(l)] = sim::sine_residual_bound(md.phi_star[l], best.zbar);
  s.mu_consistency = best.mu_cons;
  s.mu_linear_part = best.mu_spec;
  WorstBinding b;
  if (best.mu_cons <= best.mu_spec) {
    b.kind = BindingKind::kConsistency;
    b.subformula = "";
    b.line = best.cons_line;
    b.sample = Kc;
    b.time = static_cast<double>(Kc) * pb.dt;
  } else {
    b = C.binding_of(best.tag, best.g);
  }
  finish(best.mu, b);
  return s;
}

}  // namespace nadir::engine
