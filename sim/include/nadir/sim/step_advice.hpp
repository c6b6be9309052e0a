#pragma once
// The step each fixed-step integrator needs on a model (`nadir case`, docs/model.md "Which
// integrator"): forward Euler is limited by stability (|1 + Δtλ| < 1, stability.hpp) and by
// accuracy; exponential Euler (exp_euler.hpp) is stable at every step, so only accuracy limits it.
//
// Accuracy is measured, not assumed: on two probe disturbances held from t = 0 (a uniform loss on
// every channel, w = −1, a system-frequency event; and alternating signs w_c = (−1)^c, an
// inter-area swing), each scaled so that the linearised response reaches probe_df in frequency or
// probe_z in line angle, whichever comes first, the scheme is run at Δt and Δt/2 and compared with
// CVODE (rtol 1e-10) at the samples t_j = jΔt. The error is the largest |f − f_CVODE| over
// generators and samples relative to the largest frequency deviation |f_CVODE − f_0|, the worse of
// the two probes. From the two errors the local order p and the step for the target accuracy,
// Δt·(target/error)^(1/p), follow. This is an estimate for disturbances of the probe's size: the
// error of exp-euler grows with the nonlinearity (about linearly with the swing), forward Euler's
// does not vanish for small ones (its linear part is first order too).
#include <atomic>
#include <string>
#include <vector>

#include "nadir/sim/lure.hpp"

namespace nadir::sim {

/// Below this largest stable forward-Euler step (s) a case counts as stiff: `--integrator auto`
/// does not use forward Euler there (engine::choose_integrator; docs/model.md "Which integrator":
/// forward Euler then needs at least 5 times the steps exp-euler takes at the usual 5 ms).
inline constexpr double kStiffEulerStep = 1e-3;

struct StepAdviceOptions {
  double dt = 0.0;          ///< the step assessed (s) > 0, e.g. the case's recommended step
  double target = 0.01;     ///< relative error of the frequency deviation to reach, in (0, 0.5]
  double horizon = 20.0;    ///< probe length (s), ≥ 10·dt
  double probe_df = 0.5;    ///< largest frequency deviation of the probes' linear response (Hz) > 0
  double probe_z = 0.3;     ///< largest line-angle deviation of the probes' linear response (rad) > 0
  /// Euler's accuracy is not probed when its largest stable step is below this (s) > 0.
  double stiff_dt = kStiffEulerStep;
  /// Polled at every sample of the CVODE reference probes (the costly part): once set,
  /// step_advice throws core::Interrupted. Null: never stopped.
  const std::atomic<bool>* stop = nullptr;
  void validate() const;    ///< throws InputError naming the field, value, rule and a hint
};

/// What one scheme needs.
struct SchemeStep {
  std::string scheme;               ///< "euler" or "exp-euler"
  double stable_dt = 0.0;           ///< largest stable step (s), +inf for exp-euler (stable iff Δt < this)
  bool measured = false;            ///< the accuracy probe ran (Euler: not when stability limits it below stiff_dt)
  double probe_dt = 0.0;            ///< step of the first probe run (s); the second ran at half of it
  double error = 0.0;               ///< relative error of the frequency deviation at probe_dt
  double error_half = 0.0;          ///< the same at probe_dt/2
  double order = 0.0;               ///< log₂(error/error_half), clamped to [0.5, 3]
  double accurate_dt = 0.0;         ///< estimated step for the target (s), at most 10·probe_dt
  bool accurate_capped = false;     ///< accurate_dt hit the cap (the error is smaller still)
  double needed_dt = 0.0;           ///< the largest step meeting both limits (s): min(accurate, 0.9·stable)
};

struct StepAdvice {
  double dt = 0.0;                  ///< the step assessed (s)
  double target = 0.0;
  double horizon = 0.0;             ///< probe length (s)
  std::vector<double> probe_mu;     ///< μ (p.u.) of each probe (uniform loss, alternating)
  SchemeStep euler, exp_euler;
  bool stiff = false;               ///< Euler's largest stable step < stiff_dt
  // Which scheme to use is not decided here: engine::choose_integrator (the one rule of
  // `--integrator auto`) reads these measurements.
};

/// Runs the probes. InputError for bad options; a model whose linear part is unstable (some
/// Re λ > 0 besides the structural zero) has no meaningful accuracy step: InputError.
StepAdvice step_advice(const LureModel& model, const StepAdviceOptions& options);

/// x rounded down to 1, 2 or 5 times a power of ten (x > 0).
double nice_step_below(double x);

}  // namespace nadir::sim
