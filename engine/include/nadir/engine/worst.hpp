#pragma once
// Worst case over all disturbances ‖w‖∞ ≤ 1 (the paper's Problem 1), bracketed from both sides
// (docs/worst-case.md):
//
//   μ_cert(linear), μ_cert(Lur'e)  ≤  robust μ of the Euler model  ≤  μ_fals
//
// * certify(): a certified lower bound. Every signal a predicate reads (f_g, rocof_g, z_ℓ at a
//   sample) is affine in the disturbance sequence of the Euler model with v ≡ 0, so its worst
//   case over the box is an ℓ1 norm of an impulse-response row (sim/impulse.hpp), computed for all
//   samples by one recursion. For the Lur'e model, v = sin(φ*+z) − sin φ* − cos φ*·z is a second
//   bounded input, |v_ℓ| ≤ c_ℓ(z̄') while |z_ℓ| ≤ z̄', and the small-gain consistency condition
//   (the bound on |z| implied by both inputs stays ≤ z̄') closes the argument; z̄' is searched.
//   The predicate bounds go through the compiled spec's monotone operators; `or`, `eventually`
//   and `until` are thereby strengthened (∃ a time/branch that holds for every w, instead of
//   every w having its own), which keeps a valid lower bound; see `strengthened`.
// * falsify(): an adversarial search for a disturbance that breaks the spec at the smallest μ,
//   started from the sign patterns of the linear worst cases and improved on the model actually
//   simulated (adjoint sign updates through the Euler recursion, then random block sign flips).
//   Every reported μ_fals comes with a witness w that the engine's own Euler simulator and STL
//   monitor (the Checker) found violating at exactly μ_fals: an upper bound, as far as that
//   floating-point simulation is exact. Both sides are floating-point computations with the
//   stated margins (CertificateOptions::safety, sim::sine_residual_bound), not interval arithmetic.
#include <atomic>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "nadir/engine/bisect.hpp"
#include "nadir/engine/check.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/sim/scenarios.hpp"

namespace nadir::engine {

/// Which model a certificate is for.
enum class CertificateModel {
  kLinear,  ///< the linearised Euler model (v ≡ 0): exact for a conjunction of `always`
  kLure     ///< the Lur'e Euler model nadir simulates, via the sector bound and small gain
};
const char* to_string(CertificateModel model);               ///< "linear" / "lure"
CertificateModel certificate_model_from_string(std::string_view text);  ///< InputError otherwise

struct CertificateOptions {
  CertificateModel model = CertificateModel::kLure;
  /// Largest z̄' searched (rad); 0 = the spec's parameter `zbar` if it has one, else π/2.
  double zbar_max = 0.0;
  int zbar_grid = 32;       ///< grid points z̄'_i = i·zbar_max/grid of the search (Lur'e)
  int zbar_refine = 20;     ///< golden-section steps around the best grid point (Lur'e)
  double mu_max = 100.0;    ///< search cap (p.u.); μ_cert = mu_max means "not binding below it"
  double rel_tol = 1e-12;   ///< bisection tolerance on μ for specs that are not a conjunction of always
  int checkpoints = 2048;   ///< samples at which the v gains are kept (sim::ImpulseOptions)
  /// μ_cert is multiplied by (1 − safety): a relative margin against floating-point rounding of
  /// the ℓ1 sums and of the simulation, far above either (~1e-13 here).
  double safety = 1e-9;
  /// Polled by every long loop (impulse recursions, bounds over the samples): once set, certify()
  /// throws core::Interrupted. Null: never stopped.
  const std::atomic<bool>* stop = nullptr;
  void validate() const;    ///< throws InputError naming the field, value, rule and a hint
};

/// What a worst-case bound or a witness binds on: a predicate of the spec, the small-gain
/// consistency condition |z_ℓ| ≤ z̄' (the Lur'e certificate), or nothing.
enum class BindingKind { kNone, kPredicate, kConsistency };
const char* to_string(BindingKind kind);  ///< "", "predicate", "consistency"

/// Where a worst-case bound or a witness binds.
struct WorstBinding {
  BindingKind kind = BindingKind::kNone;
  std::string subformula;  ///< named sub-formula holding the predicate ("spec" when unnamed)
  std::string predicate;   ///< the predicate, e.g. "1 - rocof >= 0" ("" for consistency)
  int generator = -1;      ///< instance g (0-based) of a per-generator predicate, −1 if none
  int line = -1;           ///< line ℓ (0-based) of a zmax term or of the consistency condition
  long sample = -1;        ///< k (the predicate's sample); −1 unknown
  double time = 0.0;       ///< k·Δt (s)
};

enum class CertificateStatus {
  kOk,               ///< μ_cert certified (possibly 0 when even tiny disturbances cannot be certified)
  kNotBinding,       ///< no predicate depends on the disturbance below mu_max: μ_cert = mu_max
  kInfeasibleAtZero  ///< the undisturbed system already violates the spec: μ_cert = 0
};
const char* to_string(CertificateStatus status);

struct CertificateSummary {
  CertificateStatus status = CertificateStatus::kOk;
  CertificateModel model = CertificateModel::kLure;
  double mu = 0.0;               ///< μ_cert (p.u.): every ‖w‖∞ ≤ 1 keeps ρ ≥ ε for all μ ≤ mu
  WorstBinding binding;
  bool exact = false;            ///< linear and no strengthening: mu is the linear robust μ (− safety)
  std::vector<std::string> strengthened;  ///< operators/predicates bounded by a sufficient condition
  double zbar = 0.0;             ///< Lur'e: the z̄' of the best certificate (rad)
  double zbar_max = 0.0;         ///< Lur'e: the largest z̄' searched
  std::vector<double> sector;    ///< Lur'e: c_ℓ(z̄') per line
  double mu_consistency = 0.0;   ///< Lur'e: the largest μ the small-gain condition allows at z̄'
  double mu_linear_part = 0.0;   ///< Lur'e: the largest μ the predicates allow at z̄'
  long functionals = 0;          ///< distinct linear outputs whose gains were computed
  long samples = 0;              ///< sample-predicate pairs bounded
};

/// The certified lower bound for a problem (its model, Δt, horizon, spec, ε, hold and channels).
/// InputError for bad options.
CertificateSummary certify(const Problem& problem, const CertificateOptions& options);

struct FalsifierOptions {
  long budget = 300;         ///< simulations (each lane of the Checker counts one)
  std::uint64_t seed = 1;    ///< seed of the random block flips
  int starts = 4;            ///< sign-pattern starts: linear worst cases of the tightest predicates
  int adjoint_iterations = 6;  ///< adjoint sign updates per start (0 = none)
  int population = 8;        ///< candidates per batch of the random phase
  double mu_max = 100.0;     ///< largest μ tried
  double rel_tol = 1e-7;     ///< relative width of the threshold bracket of a witness
  bool linear_only = false;  ///< falsify the linearised model (v ≡ 0) instead of the Lur'e model
  std::optional<double> target_mu;  ///< also report when a witness first breaks the spec at this μ
  /// Polled inside every simulation and every recursion: once set, falsify() throws
  /// core::Interrupted. Null: never stopped.
  const std::atomic<bool>* stop = nullptr;
  void validate() const;
};

/// Disturbances held in memory: scenario i, step k, channel c at data[(i·steps + k)·channels + c].
class VectorScenarios final : public sim::ScenarioSource {
 public:
  VectorScenarios(int channels, long steps, std::vector<double> data);
  long count() const override { return count_; }
  int channels() const override { return channels_; }
  long steps() const override { return steps_; }
  void fill(long i, long k0, long len, std::span<double> out) const override;
  const std::vector<double>& data() const { return data_; }

 private:
  int channels_;
  long steps_, count_;
  std::vector<double> data_;
};

struct FalsifierSummary {
  bool found = false;            ///< a witness violates the spec at mu ≤ mu_max
  double mu = 0.0;               ///< μ_fals (p.u.), the smallest μ at which a witness was seen violating
  double mu_feasible = 0.0;      ///< the largest μ below mu at which the same witness was seen feasible
  std::vector<double> witness;   ///< steps × channels, row-major (‖w‖∞ ≤ 1), the best witness
  CheckResult verdict;           ///< the Checker's verdict of the witness at mu (ρ < ε)
  WorstBinding binding;          ///< from verdict.decision
  std::string origin;            ///< what produced the witness (start, adjoint step, random flips)
  long simulations = 0;          ///< simulations used (≤ budget + one final batch)
  long budget = 0;
  long simulations_to_first_violation = -1;  ///< until the first witness was seen violating
  // With options.target_mu:
  bool target_falsified = false;
  long simulations_to_target = -1;  ///< until a witness first violated at μ ≤ target
  double best_rho_at_target = 0.0;  ///< the lowest ρ seen at the target μ (the best witness's)
  std::vector<std::pair<long, double>> history;  ///< (simulations, μ_fals) at every improvement
};

/// Searches a witness for the problem; deterministic for a given seed and budget (independent of
/// the thread count). InputError for bad options.
FalsifierSummary falsify(const Problem& problem, const FalsifierOptions& options);

/// The worst-case pipeline of `nadir worst` and `nadir bisect --with-worst`.
struct WorstOptions {
  CertificateOptions certificate;  ///< its model is set per certificate (linear, then Lur'e)
  FalsifierOptions falsifier;
  bool falsify = true;             ///< false: the certificates only
  /// Also μ*_Q of the problem's Q scenarios (this bisection, its audit off) beside the bracket;
  /// the falsifier then aims at μ*_Q (falsifier.target_mu).
  std::optional<BisectOptions> scenario_solution;
  /// SIGINT/SIGTERM (or KeyboardInterrupt): polled by the bisection, both certificates and the
  /// falsifier; once set, run_worst returns with WorstSummary::interrupted.
  const std::atomic<bool>* stop = nullptr;
};

/// The robust-μ bracket for a problem: both certificates and the falsifier.
struct WorstSummary {
  CertificateSummary linear, lure;
  FalsifierSummary falsifier;     ///< meaningful when falsifier_ran
  bool falsifier_ran = false;
  /// With WorstOptions::scenario_solution: the bisection and μ*_Q (0 when infeasible at μ = 0,
  /// μ_max when not binding).
  std::optional<BisectSummary> bisect;
  std::optional<double> mu_star_q;
  /// A stop flag ended the pipeline: the certificates and the falsifier are then not reported
  /// (a bisection that completed before is: bisect, mu_star_q).
  bool interrupted = false;
  double wall_seconds = 0.0;      ///< the whole pipeline
};

/// Runs the pipeline: the bisection when asked, the linear and the Lur'e certificates, the
/// falsifier. InputError for bad options.
WorstSummary run_worst(const Problem& problem, const WorstOptions& options);

/// `nadir bisect --with-worst`: the pipeline with default options and the problem's seed beside a
/// finished bisection, the falsifier aiming at its μ*_Q when one binds (falsifier.target_mu).
WorstSummary worst_beside(const Problem& problem, const BisectSummary& bisection,
                          const std::atomic<bool>* stop = nullptr);

/// The falsifier's witness simulated to the end at μ_fals by the problem's own model, spec and
/// integrator (as `nadir simulate --scenarios-file` of the written witness would): the response a
/// report draws. InputError when the summary holds no witness (found is false).
/// `stop` (may be null): as engine::simulate, core::Interrupted once set.
TrajectoryResult witness_response(const Problem& problem, const FalsifierSummary& summary,
                                  const std::atomic<bool>* stop = nullptr);

}  // namespace nadir::engine
