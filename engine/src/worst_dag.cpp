// Structural evaluation of a compiled spec and the linear terms of its predicates (worst_internal.hpp).
#include <algorithm>
#include <cmath>
#include <deque>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "nadir/engine/error.hpp"
#include "worst_internal.hpp"

namespace nadir::engine::detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
using stl::ViewOp;
}  // namespace

DagEval::DagEval(const stl::ProgramView& view, long last) : view_(view), last_(last) {
  const std::size_t n = view.nodes.size();
  lo_.assign(n, 0);
  hi_.assign(n, -1);
  owner_.assign(n, -2);
  auto need = [&](int id, long a, long b) {
    const auto i = static_cast<std::size_t>(id);
    if (hi_[i] < lo_[i]) {
      lo_[i] = a;
      hi_[i] = b;
    } else {
      lo_[i] = std::min(lo_[i], a);
      hi_[i] = std::max(hi_[i], b);
    }
  };
  if (view.root < 0) throw InputError("worst case: the spec has no root formula");
  need(view.root, 0, 0);
  owner_[static_cast<std::size_t>(view.root)] = view.nodes[static_cast<std::size_t>(view.root)].named;
  // Kids come before parents, so a reverse sweep sees every consumer of a node before the node.
  for (int i = static_cast<int>(n) - 1; i >= 0; --i) {
    const auto& nd = view.nodes[static_cast<std::size_t>(i)];
    const auto u = static_cast<std::size_t>(i);
    if (hi_[u] < lo_[u]) continue;
    switch (nd.op) {
      case ViewOp::kAnd:
      case ViewOp::kOr:
        for (int k : nd.kids) need(k, lo_[u], hi_[u]);
        break;
      case ViewOp::kAlways:
      case ViewOp::kEventually: need(nd.kids[0], lo_[u] + nd.a, hi_[u] + nd.b); break;
      case ViewOp::kUntil:
      case ViewOp::kRelease:
        need(nd.kids[0], lo_[u], hi_[u] + nd.b - 1);
        need(nd.kids[1], lo_[u], hi_[u] + nd.b);
        break;
      default: break;
    }
    for (int k : nd.kids) {
      auto& o = owner_[static_cast<std::size_t>(k)];
      if (o == -2) {
        const int named = view.nodes[static_cast<std::size_t>(k)].named;
        o = named >= 0 ? named : owner_[u];
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    hi_[i] = std::min(hi_[i], last_);
    if (owner_[i] == -2) owner_[i] = -1;
    if (lo_[i] > hi_[i]) continue;
    const ViewOp op = view.nodes[i].op;
    if (!(op == ViewOp::kPred || op == ViewOp::kConst || op == ViewOp::kAnd || op == ViewOp::kAlways))
      min_only_ = false;
  }
}

std::vector<std::string> DagEval::strengthened() const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < view_.nodes.size(); ++i) {
    if (!live(static_cast<int>(i))) continue;
    const auto& nd = view_.nodes[i];
    const int ow = owner(static_cast<int>(i));
    const std::string where = ow >= 0 ? view_.named_names[static_cast<std::size_t>(ow)] : "spec";
    std::string what;
    switch (nd.op) {
      case ViewOp::kOr: what = "or"; break;
      case ViewOp::kEventually:
        what = "eventually[" + std::to_string(nd.a) + "," + std::to_string(nd.b) + " samples]";
        break;
      case ViewOp::kUntil: what = "until core [0," + std::to_string(nd.b) + " samples]"; break;
      case ViewOp::kRelease: what = "release core [0," + std::to_string(nd.b) + " samples] (a negated until)"; break;
      default: break;
    }
    if (!what.empty()) out.push_back(where + ": " + what);
  }
  return out;
}

Tagged DagEval::run(const Fill& fill) const {
  const std::size_t n = view_.nodes.size();
  std::vector<std::vector<Tagged>> val(n);
  std::vector<int> pending(n, 0);  // live consumers not yet computed
  for (std::size_t i = 0; i < n; ++i)
    if (live(static_cast<int>(i)))
      for (int k : view_.nodes[i].kids) ++pending[static_cast<std::size_t>(k)];
  auto at = [&](int kid, long t) -> const Tagged& {
    return val[static_cast<std::size_t>(kid)][static_cast<std::size_t>(t - lo(kid))];
  };
  // Sliding min (want_min) or max of kid over [t + a, min(t + b, last)] for t = lo … hi.
  auto slide = [&](int kid, long a, long b, long lo_t, long hi_t, bool want_min, Tagged* out) {
    std::deque<long> dq;
    long next = lo_t + a;
    const double empty = want_min ? kInf : -kInf;
    for (long t = lo_t; t <= hi_t; ++t) {
      const long wlo = t + a, whi = std::min(t + b, last_);
      for (; next <= whi; ++next) {
        const double v = at(kid, next).v;
        while (!dq.empty() && (want_min ? v < at(kid, dq.back()).v : v > at(kid, dq.back()).v)) dq.pop_back();
        dq.push_back(next);
      }
      while (!dq.empty() && dq.front() < wlo) dq.pop_front();
      out[t - lo_t] = (wlo > whi || dq.empty()) ? Tagged{empty, -1} : at(kid, dq.front());
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    const int id = static_cast<int>(i);
    if (!live(id)) continue;
    const auto& nd = view_.nodes[i];
    const long L = lo(id), Hh = hi(id);
    auto& out = val[i];
    out.assign(static_cast<std::size_t>(Hh - L + 1), Tagged{});
    switch (nd.op) {
      case ViewOp::kPred: fill(id, L, Hh, out.data()); break;
      case ViewOp::kConst:
        for (auto& x : out) x = Tagged{nd.value, -1};
        break;
      case ViewOp::kAnd:
      case ViewOp::kOr: {
        const bool mn = nd.op == ViewOp::kAnd;
        for (long t = L; t <= Hh; ++t) {
          Tagged best = at(nd.kids[0], t);
          for (std::size_t k = 1; k < nd.kids.size(); ++k) {
            const Tagged& c = at(nd.kids[k], t);
            if (mn ? c.v < best.v : c.v > best.v) best = c;
          }
          out[static_cast<std::size_t>(t - L)] = best;
        }
        break;
      }
      case ViewOp::kAlways:
      case ViewOp::kEventually:
        slide(nd.kids[0], nd.a, nd.b, L, Hh, nd.op == ViewOp::kAlways, out.data());
        break;
      case ViewOp::kUntil:
      case ViewOp::kRelease: {
        const bool until = nd.op == ViewOp::kUntil;
        const int phi = nd.kids[0], psi = nd.kids[1];
        const long tend = std::min(Hh + nd.b, last_);
        std::vector<Tagged> inf(static_cast<std::size_t>(tend - L + 1));
        inf[static_cast<std::size_t>(tend - L)] = at(psi, tend);
        for (long t = tend - 1; t >= L; --t) {
          const Tagged& p = at(phi, t);
          const Tagged& nx = inf[static_cast<std::size_t>(t + 1 - L)];
          const Tagged inner = until ? (p.v < nx.v ? p : nx) : (p.v > nx.v ? p : nx);
          const Tagged& s = at(psi, t);
          inf[static_cast<std::size_t>(t - L)] = until ? (inner.v > s.v ? inner : s) : (inner.v < s.v ? inner : s);
        }
        std::vector<Tagged> win(static_cast<std::size_t>(Hh - L + 1));
        slide(psi, 0, nd.b, L, Hh, !until, win.data());
        for (long t = L; t <= Hh; ++t) {
          const Tagged& a = win[static_cast<std::size_t>(t - L)];
          const Tagged& b = inf[static_cast<std::size_t>(t - L)];
          out[static_cast<std::size_t>(t - L)] = until ? (b.v < a.v ? b : a) : (b.v > a.v ? b : a);
        }
        break;
      }
    }
    for (int k : nd.kids)
      if (--pending[static_cast<std::size_t>(k)] == 0) std::vector<Tagged>().swap(val[static_cast<std::size_t>(k)]);
  }
  return val[static_cast<std::size_t>(view_.root)][0];
}

PredForm pred_form(const stl::ViewPredicate& p, const std::vector<std::string>& names) {
  PredForm f;
  f.c = p.c;
  for (std::size_t i = 0; i < p.signals.size(); ++i) {
    const std::string& s = names[static_cast<std::size_t>(p.signals[i])];
    if (i < p.lags.size() && p.lags[i] != 0)
      throw InputError("worst case: the spec reads past values of '" + s +
                       "' (past or rocof_window), which the certificate and the falsifier do not "
                       "support: use a spec without windowed quantities (e.g. uk)");
    if (s == "f") f.af += p.weights[i];
    else if (s == "rocof") f.ar += p.weights[i];
    else if (s == "zmax") f.az += p.weights[i];
    else
      throw InputError("worst case: the predicate reads signal '" + s +
                       "', which the certificate does not know (signals: f, rocof, zmax)");
  }
  return f;
}

sim::ImpulseOptions impulse_options(const Problem& pb, int max_checkpoints, const std::atomic<bool>* stop) {
  sim::ImpulseOptions io;
  io.stop = stop;
  io.dt = pb.dt;
  io.hold_steps = pb.hold_steps;
  io.channels = pb.active_channels();
  io.max_checkpoints = max_checkpoints;
  if (pb.options.integrator == Integrator::kExpEuler)
    io.exponential = std::make_shared<const sim::ExpEulerMatrices>(sim::exp_euler_matrices(pb.build.model, pb.dt));
  return io;
}

sim::OutputFunctional make_functional(const sim::LureModel& md, double dt, int g, double af, double ar,
                                      int line, double sz, bool end) {
  sim::OutputFunctional o;
  o.r0 = Eigen::VectorXd::Zero(md.nx);
  o.r1 = Eigen::VectorXd::Zero(md.nx);
  const double two_pi = 2.0 * std::numbers::pi;
  if (g >= 0 && (af != 0.0 || ar != 0.0)) {
    const Eigen::VectorXd e = md.C_y.row(g).transpose();
    if (!end) {
      // f_g(k) − 50 = y_g(k)/2π; rocof_g(k) = (y_g(k+1) − y_g(k))/(2πΔt).
      o.r0 += (af / two_pi - ar / (two_pi * dt)) * e;
      o.r1 += (ar / (two_pi * dt)) * e;
    } else {
      // At k = N, seen from k' = N − 1: f(N) reads x_N, rocof(N) = (y(N) − y(N−1))/(2πΔt).
      o.r0 += (-ar / (two_pi * dt)) * e;
      o.r1 += (af / two_pi + ar / (two_pi * dt)) * e;
    }
  }
  if (line >= 0 && sz != 0.0) {
    const Eigen::VectorXd cz = md.C_z.row(line).transpose();
    if (!end) o.r0 += sz * cz;
    else o.r1 += sz * cz;
  }
  return o;
}

std::string predicate_text(const stl::ViewPredicate& p, const std::vector<std::string>& names) {
  std::ostringstream s;
  s << std::setprecision(10);
  bool first = true;
  if (p.c != 0.0 || p.signals.empty()) {
    s << p.c;
    first = false;
  }
  for (std::size_t i = 0; i < p.signals.size(); ++i) {
    const double w = p.weights[i];
    const std::string& nm = names[static_cast<std::size_t>(p.signals[i])];
    if (first) s << (w < 0 ? "-" : "");
    else s << (w < 0 ? " - " : " + ");
    if (std::fabs(w) != 1.0) s << std::fabs(w) << "*";
    s << nm;
    first = false;
  }
  s << " >= 0";
  return s.str();
}

TermSet build_terms(const Problem& pb, const DagEval& dag, int checkpoints, const std::atomic<bool>* stop) {
  const sim::LureModel& md = pb.build.model;
  const stl::ProgramView& view = dag.view();
  const long N = pb.steps;
  TermSet ts;
  ts.instances = std::max(1, md.m);
  ts.terms.resize(view.nodes.size());
  std::map<std::pair<bool, std::vector<double>>, int> index;
  auto add_functional = [&](const sim::OutputFunctional& f, bool end, long klo, long khi, double& mult) -> int {
    std::vector<double> key(static_cast<std::size_t>(2 * md.nx));
    Eigen::Index arg = 0;
    double big = 0.0;
    for (Eigen::Index i = 0; i < md.nx; ++i) {
      key[static_cast<std::size_t>(i)] = f.r0[i];
      key[static_cast<std::size_t>(md.nx + i)] = f.r1[i];
    }
    for (std::size_t i = 0; i < key.size(); ++i)
      if (std::fabs(key[i]) > big) {
        big = std::fabs(key[i]);
        arg = static_cast<Eigen::Index>(i);
      }
    if (big == 0.0) return -1;
    mult = key[static_cast<std::size_t>(arg)];
    for (double& x : key) x /= mult;
    auto [it, fresh] = index.emplace(std::make_pair(end, key), static_cast<int>(ts.functionals.size()));
    if (fresh) {
      Functional F;
      F.f.r0 = f.r0 / mult;
      F.f.r1 = f.r1 / mult;
      F.end = end;
      F.klo = klo;
      F.khi = khi;
      ts.functionals.push_back(std::move(F));
    } else {
      Functional& F = ts.functionals[static_cast<std::size_t>(it->second)];
      F.klo = std::min(F.klo, klo);
      F.khi = std::max(F.khi, khi);
    }
    return it->second;
  };
  for (std::size_t i = 0; i < view.nodes.size(); ++i) {
    const auto& nd = view.nodes[i];
    if (nd.op != stl::ViewOp::kPred || !dag.live(static_cast<int>(i))) continue;
    const auto& vp = view.preds[static_cast<std::size_t>(nd.pred)];
    const PredForm pf = pred_form(vp, view.signal_names);
    const double c0 = pf.c + md.f_nominal * pf.af;  // f = f_nominal + y/2π
    const long lo = dag.lo(static_cast<int>(i)), hi = dag.hi(static_cast<int>(i));
    const bool per_gen = pf.af != 0.0 || pf.ar != 0.0;
    if (pf.az > 0.0) {
      const int ow = dag.owner(static_cast<int>(i));
      ts.strengthened.push_back((ow >= 0 ? view.named_names[static_cast<std::size_t>(ow)] : std::string("spec")) +
                                ": " + predicate_text(vp, view.signal_names) +
                                " (zmax with a positive coefficient, bounded below by 0)");
    }
    auto& per_inst = ts.terms[i];
    per_inst.resize(static_cast<std::size_t>(ts.instances));
    for (int g = 0; g < ts.instances; ++g) {
      if (!per_gen && g > 0) {
        per_inst[static_cast<std::size_t>(g)] = per_inst[0];
        continue;
      }
      PredTerms& pt = per_inst[static_cast<std::size_t>(g)];
      pt.use_end = pf.ar != 0.0 && hi == N;
      for (int pass = 0; pass < 2; ++pass) {
        const bool end = pass == 1;
        if (end && !pt.use_end) continue;
        const long klo = end ? N - 1 : lo;
        const long khi = end ? N - 1 : (pf.ar != 0.0 ? std::min(hi, N - 1) : hi);
        if (!end && khi < klo) continue;  // only sample N is read
        auto& list = end ? pt.end : pt.main;
        auto add = [&](int line, double sz) {
          const sim::OutputFunctional f = make_functional(md, pb.dt, md.m > 0 ? g : -1, pf.af, pf.ar, line, sz, end);
          double mult = 1.0;
          const int fi = add_functional(f, end, klo, khi, mult);
          list.push_back(Term{fi, fi < 0 ? 0.0 : mult, c0, line});
        };
        if (pf.az < 0.0) {
          // L(x) + a_z·max_ℓ |z_ℓ| = min over ℓ, σ of L(x) − |a_z|·σ·z_ℓ; without L both signs
          // have the same gain and the same worst case.
          for (int l = 0; l < md.lines; ++l) {
            add(l, pf.az);
            if (per_gen) add(l, -pf.az);
          }
        } else {
          add(-1, 0.0);
        }
      }
      ts.max_terms = std::max(ts.max_terms, static_cast<int>(pt.main.size() + pt.end.size()));
    }
  }
  const sim::ImpulseOptions io = impulse_options(pb, checkpoints, stop);
  // Memory, before any of it is taken: each functional keeps its gain at every sample it needs
  // (≤ N + 1 doubles), and with a hold H > 1 each running l1_bounds its prefix sums ((N + 2) ×
  // channels doubles; one per worker thread). A huge horizon is refused here with the sizes,
  // never with bad_alloc.
  {
    const double n1 = static_cast<double>(N) + 2.0;
    const double workers = std::min<double>(static_cast<double>(ts.functionals.size()),
                                            static_cast<double>(tbb::this_task_arena::max_concurrency()));
    const double prefix = pb.hold_steps > 1 ? workers * n1 * static_cast<double>(pb.active_channels().size()) : 0.0;
    require_memory(8.0 * (static_cast<double>(ts.functionals.size()) * n1 + prefix),
                   "the worst case's table of impulse-response gains (" + std::to_string(ts.functionals.size()) +
                       " linear outputs over " + std::to_string(N) + " steps)",
                   "use a shorter --horizon or a larger --dt");
  }
  tbb::parallel_for(std::size_t{0}, ts.functionals.size(), [&](std::size_t j) {
    Functional& F = ts.functionals[j];
    F.bounds = sim::l1_bounds(md, io, F.f, F.klo, F.khi);
  });
  return ts;
}

const Term& term_of(const TermSet& ts, int node, int instance, int sub) {
  const PredTerms& pt = ts.terms[static_cast<std::size_t>(node)][static_cast<std::size_t>(instance)];
  return static_cast<std::size_t>(sub) < pt.main.size() ? pt.main[static_cast<std::size_t>(sub)]
                                                         : pt.end[static_cast<std::size_t>(sub) - pt.main.size()];
}

std::vector<LinearCandidate> linear_candidates(const Problem& pb, const DagEval& dag, const TermSet& ts) {
  std::vector<LinearCandidate> out;
  const double eps = pb.options.eps;
  const long N = pb.steps;
  for (std::size_t i = 0; i < ts.terms.size(); ++i) {
    if (ts.terms[i].empty()) continue;
    const long lo = dag.lo(static_cast<int>(i)), hi = dag.hi(static_cast<int>(i));
    for (int g = 0; g < ts.instances; ++g) {
      const PredTerms& pt = ts.terms[i][static_cast<std::size_t>(g)];
      LinearCandidate best;
      best.mu = kInf;
      for (long k = lo; k <= hi; ++k) {
        const bool end = pt.use_end && k == N;
        const auto& list = end ? pt.end : pt.main;
        const long kr = end ? N - 1 : k;
        for (std::size_t s = 0; s < list.size(); ++s) {
          const Term& t = list[s];
          if (t.functional < 0) continue;
          const Functional& F = ts.functionals[static_cast<std::size_t>(t.functional)];
          const double gain = std::fabs(t.mult) * F.bounds.gamma_u[static_cast<std::size_t>(kr - F.klo)];
          if (!(gain > 0.0)) continue;
          const double mu = std::max(0.0, (t.c0 - eps) / gain);
          if (mu < best.mu) {
            best.mu = mu;
            best.node = static_cast<int>(i);
            best.instance = g;
            best.sub = static_cast<int>(end ? pt.main.size() + s : s);
            best.k = k;
          }
        }
      }
      if (best.node >= 0) out.push_back(best);
      const auto& vp = dag.view().preds[static_cast<std::size_t>(dag.view().nodes[i].pred)];
      if (!pred_form(vp, dag.view().signal_names).af && !pred_form(vp, dag.view().signal_names).ar) break;
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const LinearCandidate& a, const LinearCandidate& b) { return a.mu < b.mu; });
  return out;
}

}  // namespace nadir::engine::detail
