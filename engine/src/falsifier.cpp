// Adversarial search for a disturbance that breaks the spec at the smallest μ (worst.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

#include "nadir/core/error.hpp"
#include "nadir/core/format.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/engine/worst.hpp"
#include "nadir/sim/impulse.hpp"
#include "worst_internal.hpp"

namespace nadir::engine {

void FalsifierOptions::validate() const {
  // Values as an ostream prints them (6 significant digits).
  auto req = [](bool ok, const char* field, double v, const char* rule) {
    require(ok, std::string("FalsifierOptions.") + field, core::significant(v), rule);
  };
  req(budget >= 70, "budget", static_cast<double>(budget),
      "needs at least 70 simulations (58 are kept for the final bracket and verdict; e.g. --budget 300)");
  req(starts >= 1, "starts", starts, "needs at least one sign-pattern start");
  req(adjoint_iterations >= 0, "adjoint_iterations", adjoint_iterations, "must be ≥ 0");
  req(population >= 1 && population <= 256, "population", population, "must lie in 1 … 256");
  req(mu_max > 0.0 && std::isfinite(mu_max), "mu_max", mu_max, "must be a positive number of p.u.");
  req(rel_tol > 0.0 && rel_tol < 0.1, "rel_tol", rel_tol, "must lie in (0, 0.1), e.g. 1e-7");
  req(!target_mu || *target_mu >= 0.0, "target_mu", target_mu ? *target_mu : 0.0, "must be ≥ 0");
}

VectorScenarios::VectorScenarios(int channels, long steps, std::vector<double> data)
    : channels_(channels), steps_(steps), data_(std::move(data)) {
  const long per = static_cast<long>(channels) * steps;
  if (channels < 1 || steps < 1 || per == 0 || static_cast<long>(data_.size()) % per != 0 || data_.empty())
    throw InputError("VectorScenarios: " + std::to_string(data_.size()) + " values are not a whole number of " +
                     std::to_string(steps) + " × " + std::to_string(channels) + " scenarios");
  count_ = static_cast<long>(data_.size()) / per;
}

void VectorScenarios::fill(long i, long k0, long len, std::span<double> out) const {
  if (i < 0 || i >= count_ || k0 < 0 || len < 0 || k0 + len > steps_ ||
      static_cast<long>(out.size()) < len * channels_)
    throw std::out_of_range("VectorScenarios::fill: request outside the scenario set");
  const double* src = data_.data() + (i * steps_ + k0) * channels_;
  std::copy(src, src + len * channels_, out.begin());
}

namespace {

using detail::Tagged;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Witness {
  std::vector<double> w;
  double hi = kInf;  // verified violating
  double lo = 0.0;   // verified feasible (or 0)
  CheckResult at_hi;
  std::string origin;  // the start
  int adjoint = 0;     // adjoint sign updates kept
  int flips = 0;       // random block flips kept
};

class Falsifier {
 public:
  Falsifier(const Problem& pb, const FalsifierOptions& o)
      : pb_(pb), opt_(o), md_(pb.build.model), view_(stl::view(*pb.program)), dag_(view_, pb.steps),
        N_(pb.steps), nc_(md_.channels()), rng_(o.seed) {
    codec_.nodes = static_cast<long>(view_.nodes.size());
    codec_.subs = std::max(1, md_.lines);
    co_ = pb.check;
    co_.euler.linear_only = o.linear_only;
    co_.stop = o.stop;
    // The discrete model the Checker simulates: forward Euler, or exp-euler's Φ, Γ_u, Γ_v.
    io_ = detail::impulse_options(pb, 2048, o.stop);
    if (io_.exponential) {
      Abar_ = io_.exponential->Phi;
      Bu_ = io_.exponential->Gamma_u;
      Bv_ = io_.exponential->Gamma_v;
    } else {
      Abar_ = Eigen::MatrixXd::Identity(md_.nx, md_.nx) + pb.dt * md_.A;
      Bu_ = pb.dt * md_.B_u;
      Bv_ = pb.dt * md_.B_v;
    }
    chans_ = pb.active_channels();
    // Memory of the search, O(N): the state trajectory of an adjoint step ((N + 1) × nx doubles),
    // its gradient and the best and the candidate disturbance (N × channels doubles each), alive
    // together. Refused with the sizes, never bad_alloc.
    const double n1 = static_cast<double>(N_) + 1.0;
    require_memory(8.0 * n1 * (static_cast<double>(md_.nx) + 3.0 * nc_),
                   "the falsifier's trajectories and witnesses (" + std::to_string(N_) + " steps of " +
                       std::to_string(md_.nx) + " states and " + std::to_string(nc_) + " channels)",
                   "use a shorter --horizon or a larger --dt, or --no-falsify");
  }

  FalsifierSummary run();

 private:
  // ---- the Checker: every lane is one simulation ----
  // A candidate is a base disturbance with an optional negated run [j0, j1) of channel c, read
  // on the fly (no copy of the N × channels sequence per lane).
  struct Cand {
    const std::vector<double>* base = nullptr;
    int c = -1;
    long j0 = 0, j1 = 0;
  };
  class CandSource final : public sim::ScenarioSource {
   public:
    CandSource(int channels, long steps, std::vector<Cand> cands) : nc_(channels), n_(steps), c_(std::move(cands)) {}
    long count() const override { return static_cast<long>(c_.size()); }
    int channels() const override { return nc_; }
    long steps() const override { return n_; }
    void fill(long i, long k0, long len, std::span<double> out) const override {
      if (i < 0 || i >= count() || k0 < 0 || len < 0 || k0 + len > n_ || static_cast<long>(out.size()) < len * nc_)
        throw std::out_of_range("falsifier candidates: request outside the scenario set");
      const Cand& c = c_[static_cast<std::size_t>(i)];
      const double* src = c.base->data() + k0 * nc_;
      std::copy(src, src + len * nc_, out.begin());
      if (c.c >= 0)
        for (long j = std::max(k0, c.j0); j < std::min(k0 + len, c.j1); ++j)
          out[static_cast<std::size_t>((j - k0) * nc_ + c.c)] = -out[static_cast<std::size_t>((j - k0) * nc_ + c.c)];
    }

   private:
    int nc_;
    long n_;
    std::vector<Cand> c_;
  };
  // results[j] = verdict of candidate scen[j] at mus[j].
  std::vector<CheckResult> check(std::vector<Cand> cands, const std::vector<long>& scen, const std::vector<double>& mus,
                                 bool early) {
    CandSource src(nc_, N_, std::move(cands));
    CheckOptions co = co_;
    co.early_stop = early;
    Checker checker(md_, *pb_.program, src, co);
    std::vector<sim::LaneJob> jobs(mus.size());
    for (std::size_t i = 0; i < mus.size(); ++i) jobs[i] = sim::LaneJob{scen[i], mus[i]};
    std::vector<CheckResult> res(mus.size());
    checker.check(jobs, res);
    // A stopped simulation's verdict is not one: leave before it is counted.
    core::throw_if_stopped(opt_.stop);
    sims_ += static_cast<long>(mus.size());
    for (std::size_t i = 0; i < res.size(); ++i) note(mus[i], res[i]);
    return res;
  }
  std::vector<CheckResult> check_one(const std::vector<double>& w, const std::vector<double>& mus, bool early = true) {
    return check({Cand{&w}}, std::vector<long>(mus.size(), 0), mus, early);
  }
  void note(double mu, const CheckResult& r) {
    if (r.feasible) return;
    if (first_violation_ < 0) first_violation_ = sims_;
    if (opt_.target_mu && mu <= *opt_.target_mu && target_sims_ < 0) target_sims_ = sims_;
  }
  long left() const { return opt_.budget - sims_; }

  // A ladder of μ values for w: the smallest violating one becomes hi, the one below it lo.
  bool ladder(Witness& c, const std::vector<double>& mus_in) {
    std::vector<double> mus;
    for (double m : mus_in)
      if (m > 0.0 && m <= opt_.mu_max && (mus.empty() || m > mus.back())) mus.push_back(m);
    if (mus.empty()) return false;
    const auto res = check_one(c.w, mus);
    for (std::size_t j = 0; j < mus.size(); ++j) {
      if (!res[j].feasible) {
        if (mus[j] < c.hi) {
          c.hi = mus[j];
          c.at_hi = res[j];
          c.lo = j > 0 ? mus[j - 1] : 0.0;
          return true;
        }
        return false;
      }
    }
    return false;
  }
  // Octasection of [lo, hi] (hi verified violating) to a relative width rel, within the budget.
  void refine(Witness& c, double rel, long reserve) {
    while (c.hi - c.lo > rel * c.hi && left() - 7 >= reserve) {
      std::vector<double> pts;
      for (int j = 1; j <= 7; ++j) pts.push_back(c.lo + (c.hi - c.lo) * j / 8.0);
      const auto res = check_one(c.w, pts);
      bool moved = false;
      for (int j = 0; j < 7; ++j) {
        if (!res[static_cast<std::size_t>(j)].feasible) {
          c.lo = j > 0 ? pts[static_cast<std::size_t>(j - 1)] : c.lo;
          c.hi = pts[static_cast<std::size_t>(j)];
          c.at_hi = res[static_cast<std::size_t>(j)];
          moved = true;
          break;
        }
      }
      if (!moved) c.lo = pts[6];
    }
  }
  void improve(Witness& best, Witness cand) {
    if (cand.hi < best.hi) {
      best = std::move(cand);
      history_.emplace_back(sims_, best.hi);
    }
  }

  // ---- own dense simulation (for the adjoint) ----
  struct Traj {
    std::vector<double> x;  // (N+1) × nx
  };
  Traj simulate(const std::vector<double>& w, double mu) {
    const int nx = md_.nx;
    Traj t;
    t.x.assign(static_cast<std::size_t>(N_ + 1) * static_cast<std::size_t>(nx), 0.0);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(nx), nxt(nx), wk(nc_), v(md_.lines);
    for (long k = 0; k < N_; ++k) {
      if ((k & 4095) == 0) core::throw_if_stopped(opt_.stop);
      for (int c = 0; c < nc_; ++c) wk[c] = w[static_cast<std::size_t>(k * nc_ + c)];
      nxt.noalias() = Abar_ * x;
      nxt.noalias() += Bu_ * (mu * wk);
      if (!opt_.linear_only) {
        const Eigen::VectorXd z = md_.C_z * x;
        for (int l = 0; l < md_.lines; ++l)
          v[l] = std::sin(md_.phi_star[l] + z[l]) - std::sin(md_.phi_star[l]) - std::cos(md_.phi_star[l]) * z[l];
        nxt.noalias() += Bv_ * v;
      }
      x.swap(nxt);
      if (!x.allFinite()) break;
      std::copy(x.data(), x.data() + nx, t.x.begin() + (k + 1) * nx);
    }
    ++sims_;
    return t;
  }
  Eigen::Map<const Eigen::VectorXd> xs(const Traj& t, long k) const {
    return Eigen::Map<const Eigen::VectorXd>(t.x.data() + k * md_.nx, md_.nx);
  }
  // ρ of the spec on the own trajectory with the binding (predicate node, sample, zmax line).
  std::pair<Tagged, int> robustness(const Traj& t) const {
    const double two_pi = 2.0 * std::numbers::pi;
    Tagged best{kInf, -1};
    int best_g = 0;
    const int inst = std::max(1, md_.m);
    for (int g = 0; g < inst; ++g) {
      auto f_at = [&](long k) {
        return md_.m > 0 ? md_.f_nominal + md_.C_y.row(g).dot(xs(t, k)) / two_pi : md_.f_nominal;
      };
      const Tagged r = dag_.run([&](int node, long lo, long hi, Tagged* out) {
        const auto& vp = view_.preds[static_cast<std::size_t>(view_.nodes[static_cast<std::size_t>(node)].pred)];
        const detail::PredForm pf = detail::pred_form(vp, view_.signal_names);
        for (long k = lo; k <= hi; ++k) {
          double val = pf.c;
          int arg = 0;
          if (pf.af != 0.0) val += pf.af * f_at(k);
          if (pf.ar != 0.0) {
            const long k0 = k < N_ ? k : N_ - 1;
            val += pf.ar * (f_at(k0 + 1) - f_at(k0)) / pb_.dt;
          }
          if (pf.az != 0.0) {
            const Eigen::VectorXd z = md_.C_z * xs(t, k);
            double zm = -1.0;
            for (int l = 0; l < md_.lines; ++l)
              if (std::fabs(z[l]) > zm) {
                zm = std::fabs(z[l]);
                arg = l;
              }
            val += pf.az * std::max(zm, 0.0);
          }
          out[k - lo] = Tagged{val, codec_.pack(k, node, arg)};
        }
      });
      if (g == 0 || r.v < best.v) {
        best = r;
        best_g = g;
      }
    }
    return {best, best_g};
  }
  // w' = −sign(∂(binding predicate)/∂w) through the Euler recursion at μ (adjoint pass).
  bool adjoint_step(const std::vector<double>& w, double mu, std::vector<double>& out, long& kbind) {
    const Traj t = simulate(w, mu);
    const auto [rho, g] = robustness(t);
    if (rho.tag < 0) return false;
    long k = 0;
    int node = 0, line = 0;
    codec_.unpack(rho.tag, k, node, line);
    kbind = k;
    const auto& vp = view_.preds[static_cast<std::size_t>(view_.nodes[static_cast<std::size_t>(node)].pred)];
    const detail::PredForm pf = detail::pred_form(vp, view_.signal_names);
    const bool end = pf.ar != 0.0 && k == N_;
    double sz = 0.0;
    if (pf.az != 0.0) {
      const double z = md_.C_z.row(line).dot(xs(t, k));
      sz = pf.az * (z >= 0.0 ? 1.0 : -1.0);
    }
    const sim::OutputFunctional F = detail::make_functional(md_, pb_.dt, md_.m > 0 ? g : -1, pf.af, pf.ar,
                                                            pf.az != 0.0 ? line : -1, sz, end);
    const long kr = end ? N_ - 1 : k;
    if (kr >= N_) {  // an output at sample N without feedthrough: its last input is w_{N−1}
      // o(N) = r0·x_N: treat as λ_N = r0 with no w_N.
    }
    const int nx = md_.nx;
    auto jac_t = [&](long j, const Eigen::RowVectorXd& lam) {  // λ·J_j
      Eigen::RowVectorXd r = lam * Abar_;
      if (!opt_.linear_only) {
        const Eigen::VectorXd z = md_.C_z * xs(t, j);
        Eigen::RowVectorXd lv = lam * Bv_;
        for (int l = 0; l < md_.lines; ++l) lv[l] *= std::cos(md_.phi_star[l] + z[l]) - std::cos(md_.phi_star[l]);
        r += lv * md_.C_z;
      }
      return r;
    };
    // grad(j) = λ_{j+1} B̄_u (the factor μ > 0 does not change signs).
    std::vector<double> grad(static_cast<std::size_t>(N_) * static_cast<std::size_t>(nc_), 0.0);
    Eigen::RowVectorXd lam_next = F.r1.transpose();   // λ_{kr+1}
    Eigen::RowVectorXd lam;
    long jtop = kr;
    if (kr <= N_ - 1) {
      const Eigen::RowVectorXd gk = lam_next * Bu_;
      for (int c = 0; c < nc_; ++c) grad[static_cast<std::size_t>(kr * nc_ + c)] = gk[c];
      lam = F.r0.transpose() + jac_t(kr, lam_next);  // λ_kr
    } else {
      lam = F.r0.transpose();  // kr = N: λ_N
    }
    (void)nx;
    for (long j = jtop - 1; j >= 0; --j) {
      if ((j & 4095) == 0) core::throw_if_stopped(opt_.stop);
      const Eigen::RowVectorXd gj = lam * Bu_;
      for (int c = 0; c < nc_; ++c) grad[static_cast<std::size_t>(j * nc_ + c)] = gj[c];
      lam = jac_t(j, lam);
    }
    out = w;
    const long H = pb_.hold_steps;
    const long last_j = std::min(kr, N_ - 1);
    bool changed = false;
    for (long b0 = 0; b0 <= last_j; b0 += H) {
      const long b1 = std::min(b0 + H, N_);
      for (int c : chans_) {
        double s = 0.0;
        for (long j = b0; j < b1 && j <= last_j; ++j) s += grad[static_cast<std::size_t>(j * nc_ + c)];
        if (s == 0.0) continue;
        const double val = s > 0.0 ? -1.0 : 1.0;
        for (long j = b0; j < b1; ++j) {
          auto& x = out[static_cast<std::size_t>(j * nc_ + c)];
          if (x != val) changed = true;
          x = val;
        }
      }
    }
    return changed;
  }

  const Problem& pb_;
  FalsifierOptions opt_;
  const sim::LureModel& md_;
  stl::ProgramView view_;
  detail::DagEval dag_;
  detail::TagCodec codec_;
  long N_;
  int nc_;
  CheckOptions co_;
  sim::ImpulseOptions io_;  // the problem's discrete model (default checkpoints)
  Eigen::MatrixXd Abar_, Bu_, Bv_;
  std::vector<int> chans_;
  std::mt19937_64 rng_;
  long sims_ = 0;
  long first_violation_ = -1;
  long target_sims_ = -1;
  std::vector<std::pair<long, double>> history_;
};

FalsifierSummary Falsifier::run() {
  FalsifierSummary out;
  out.budget = opt_.budget;
  const long reserve = 7 * 8 + 2;  // final refinement (8 rounds: 8⁻⁸ ≈ 6e-8), the exact verdict, the target run
  Witness best;
  // The undisturbed system first: if it already fails, μ_fals = 0 with w = 0.
  {
    Witness zero;
    zero.w.assign(static_cast<std::size_t>(N_ * nc_), 0.0);
    const auto r = check_one(zero.w, {0.0}, false);
    if (!r[0].feasible) {
      zero.hi = 0.0;
      zero.at_hi = r[0];
      zero.origin = "the undisturbed system (μ = 0) already violates the spec";
      best = std::move(zero);
      history_.emplace_back(sims_, 0.0);
    }
  }
  if (best.hi > 0.0) {
    // ---- phase 1: sign patterns of the linear worst cases of the tightest predicates ----
    detail::TermSet ts = detail::build_terms(pb_, dag_, 16, opt_.stop);
    const auto cands = detail::linear_candidates(pb_, dag_, ts);
    const sim::ImpulseOptions& io = io_;
    int used = 0;
    for (const auto& cd : cands) {
      if (used >= opt_.starts || left() - 8 < reserve) break;
      ++used;
      const detail::Term& t = detail::term_of(ts, cd.node, cd.instance, cd.sub);
      const auto& F = ts.functionals[static_cast<std::size_t>(t.functional)];
      sim::OutputFunctional f{t.mult * F.f.r0, t.mult * F.f.r1};
      const long kr = F.end ? N_ - 1 : cd.k;
      Witness c;
      c.w = sim::worst_sign_pattern(md_, io, f, std::min(kr, N_ - 1), N_);
      std::ostringstream os;
      const int ow = dag_.owner(cd.node);
      os << "sign pattern of the linear worst case of '"
         << (ow >= 0 ? view_.named_names[static_cast<std::size_t>(ow)] : std::string("spec")) << "' at t = "
         << static_cast<double>(cd.k) * pb_.dt << " s";
      c.origin = os.str();
      const double g = std::max(cd.mu, 1e-12);
      bool hit = ladder(c, {0.5 * g, 0.7 * g, 0.85 * g, 0.95 * g, 1.0 * g, 1.05 * g, 1.25 * g, 1.6 * g});
      if (!hit && left() - 8 >= reserve) hit = ladder(c, {2 * g, 3 * g, 5 * g, 8 * g, 13 * g, 21 * g, 34 * g, opt_.mu_max});
      if (hit) improve(best, std::move(c));
    }
    if (best.hi < kInf) refine(best, 1e-3, reserve);
    // ---- phase 2: adjoint sign updates at the feasible side of the bracket ----
    long kbind = N_;
    for (int it = 0; it < opt_.adjoint_iterations && best.hi < kInf; ++it) {
      if (left() - 10 < reserve) break;
      Witness c;
      const double mu_ref = best.lo > 0.0 ? best.lo : 0.5 * best.hi;
      if (!adjoint_step(best.w, mu_ref, c.w, kbind)) break;
      c.origin = best.origin;
      c.adjoint = best.adjoint + 1;
      c.flips = best.flips;
      // Only a violation at or below the best witness's verified feasible point is an
      // improvement (its hi is known only to the bracket's width).
      const double h = best.lo > 0.0 ? best.lo : best.hi;
      if (!ladder(c, {0.5 * h, 0.8 * h, 0.9 * h, 0.95 * h, 0.98 * h, 0.99 * h, 0.997 * h, h})) break;
      refine(c, 1e-3, reserve);
      const double before = best.hi;
      improve(best, std::move(c));
      if (best.hi >= before) break;
    }
    // ---- phase 3: random block sign flips, tested just below μ_fals ----
    if (best.hi < kInf && !chans_.empty()) {
      const long H = pb_.hold_steps;
      const long blocks = std::max(1L, std::min(kbind, N_ - 1) / H + 1);
      double delta = 1e-2;
      std::uniform_int_distribution<int> pick_c(0, static_cast<int>(chans_.size()) - 1);
      std::uniform_int_distribution<long> pick_b(0, blocks - 1);
      std::geometric_distribution<long> pick_len(std::max(1e-3, 1.0 / std::max(2.0, static_cast<double>(blocks) / 16.0)));
      while (left() - opt_.population >= reserve) {
        std::vector<Cand> pop;
        for (int p = 0; p < opt_.population; ++p) {
          const int c = chans_[static_cast<std::size_t>(pick_c(rng_))];
          const long b0 = pick_b(rng_);
          const long len = 1 + pick_len(rng_);
          pop.push_back(Cand{&best.w, c, b0 * H, std::min(N_, std::min(blocks, b0 + len) * H)});
        }
        const double mu = (best.lo > 0.0 ? best.lo : best.hi) * (1.0 - delta);  // below the verified feasible point
        std::vector<long> scen(pop.size());
        for (std::size_t i = 0; i < scen.size(); ++i) scen[i] = static_cast<long>(i);
        const auto res = check(pop, scen, std::vector<double>(pop.size(), mu), true);
        int hit = -1;
        for (std::size_t i = 0; i < res.size(); ++i)
          if (!res[i].feasible) {
            hit = static_cast<int>(i);
            break;
          }
        if (hit >= 0) {
          const Cand& h = pop[static_cast<std::size_t>(hit)];
          Witness c;
          c.w = best.w;
          for (long j = h.j0; j < h.j1; ++j) c.w[static_cast<std::size_t>(j * nc_ + h.c)] *= -1.0;
          c.hi = mu;
          c.at_hi = res[static_cast<std::size_t>(hit)];
          c.lo = mu * (1.0 - 4.0 * delta);  // a guess, verified before the final bracket
          c.origin = best.origin;
          c.flips = best.flips + 1;
          c.adjoint = best.adjoint;
          improve(best, std::move(c));
        } else {
          delta = std::max(delta * 0.5, 1e-4);
        }
      }
    }
    // ---- final: a verified feasible lower end, then the bracket to rel_tol ----
    if (best.hi < kInf && best.hi > 0.0) {
      while (best.lo > 0.0 && left() >= 3) {
        const auto r = check_one(best.w, {best.lo});
        if (r[0].feasible) break;
        best.hi = best.lo;
        best.at_hi = r[0];
        best.lo *= 0.5;
      }
      refine(best, opt_.rel_tol, 2);
    }
  }
  if (best.hi < kInf) {
    out.found = true;
    out.mu = best.hi;
    out.mu_feasible = best.lo;
    // The exact verdict of the witness at μ_fals (run to the end, every sub-formula).
    const auto r = check_one(best.w, {best.hi}, false);
    out.verdict = r[0];
    if (r[0].feasible) {
      // Cannot happen (the same Checker saw it violate); kept honest rather than asserted.
      out.found = false;
    }
    out.witness = std::move(best.w);
    out.origin = best.origin;
    if (best.adjoint > 0) out.origin += ", then " + std::to_string(best.adjoint) + " adjoint sign update(s)";
    if (best.flips > 0) out.origin += ", then " + std::to_string(best.flips) + " random block flip(s)";
    const auto& names = pb_.program->subformula_names();
    const auto& d = out.verdict.decision;
    out.binding.kind = BindingKind::kPredicate;
    out.binding.subformula = d.subformula >= 0 && d.subformula < static_cast<int>(names.size()) ? names[static_cast<std::size_t>(d.subformula)] : "spec";
    out.binding.generator = d.instance;
    out.binding.sample = d.sample;
    out.binding.time = static_cast<double>(d.sample) * pb_.dt;
    if (opt_.target_mu && *opt_.target_mu > 0.0) {
      const auto rt = check_one(out.witness, {*opt_.target_mu}, false);
      out.best_rho_at_target = rt[0].rho_lower;
      out.target_falsified = !rt[0].feasible;
    }
  }
  out.simulations = sims_;
  out.simulations_to_first_violation = first_violation_;
  out.simulations_to_target = target_sims_;
  if (opt_.target_mu && target_sims_ >= 0) out.target_falsified = true;
  out.history = history_;
  return out;
}

}  // namespace

FalsifierSummary falsify(const Problem& problem, const FalsifierOptions& options) {
  options.validate();
  Falsifier f(problem, options);
  return f.run();
}

}  // namespace nadir::engine
