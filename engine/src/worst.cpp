#include "nadir/engine/worst.hpp"

#include <chrono>

#include "nadir/core/error.hpp"
#include "nadir/engine/error.hpp"

namespace nadir::engine {

const char* to_string(BindingKind kind) {
  switch (kind) {
    case BindingKind::kNone: return "";
    case BindingKind::kPredicate: return "predicate";
    case BindingKind::kConsistency: return "consistency";
  }
  return "?";
}

WorstSummary run_worst(const Problem& pb, const WorstOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  WorstSummary w;
  auto done = [&] {
    w.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return w;
  };
  FalsifierOptions fo = options.falsifier;
  fo.stop = options.stop;
  if (options.scenario_solution) {
    BisectOptions bo = *options.scenario_solution;
    bo.audit_points = 0;  // μ*_Q alone: the risk statement belongs to `nadir bisect`
    bo.validate(pb.Q);
    const auto checker = pb.make_checker();
    w.bisect = bisect(*checker, pb.Q, bo, nullptr, options.stop);
    if (w.bisect->status == BisectStatus::kInterrupted) {
      w.interrupted = true;
      return done();
    }
    if (w.bisect->status == BisectStatus::kOk || w.bisect->status == BisectStatus::kNotBinding)
      w.mu_star_q = w.bisect->mu_star;
    if (w.bisect->status == BisectStatus::kInfeasibleAtZero) w.mu_star_q = 0.0;
    if (w.mu_star_q) fo.target_mu = *w.mu_star_q;
  }
  CertificateOptions co = options.certificate;
  co.stop = options.stop;
  try {
    co.model = CertificateModel::kLinear;
    w.linear = certify(pb, co);
    co.model = CertificateModel::kLure;
    w.lure = certify(pb, co);
    if (options.falsify) {
      w.falsifier = falsify(pb, fo);
      w.falsifier_ran = true;
    }
  } catch (const core::Interrupted&) {
    // Nothing of the unfinished pipeline is reported; a finished bisection is.
    WorstSummary kept;
    kept.bisect = std::move(w.bisect);
    kept.mu_star_q = w.mu_star_q;
    kept.interrupted = true;
    w = std::move(kept);
  }
  return done();
}

WorstSummary worst_beside(const Problem& pb, const BisectSummary& bisection, const std::atomic<bool>* stop) {
  WorstOptions wo;
  wo.falsifier.seed = pb.options.seed;
  wo.stop = stop;
  if (bisection.status == BisectStatus::kOk) wo.falsifier.target_mu = bisection.mu_star;
  return run_worst(pb, wo);
}

TrajectoryResult witness_response(const Problem& pb, const FalsifierSummary& summary, const std::atomic<bool>* stop) {
  if (!summary.found) throw InputError("witness_response: the falsifier found no witness to simulate");
  const VectorScenarios witness(pb.build.model.channels(), pb.steps, summary.witness);
  CheckOptions co = pb.check;
  co.stop = stop;
  const Checker checker(pb.build.model, *pb.program, witness, co);
  TrajectoryResult r = simulate_trajectory(checker, sim::LaneJob{0, summary.mu});
  if (r.verdict.interrupted()) throw core::Interrupted();
  return r;
}

}  // namespace nadir::engine
