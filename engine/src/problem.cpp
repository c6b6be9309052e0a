#include "nadir/engine/problem.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>

#include <spdlog/spdlog.h>

#include "nadir/core/error.hpp"
#include "nadir/core/format.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/case_summary.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/engine/integrator_choice.hpp"
#include "nadir/sim/case_io.hpp"
#include "nadir/sim/profile_file.hpp"
#include "nadir/sim/stability.hpp"
#include "nadir/sim/step_advice.hpp"

namespace nadir::engine {

void ProblemOptions::validate() const {
  using std::to_string;
  require(dt >= 0.0 && std::isfinite(dt), "option dt", to_string(dt), "must be > 0 seconds (0 = the case's step)");
  require(horizon >= 0.0 && std::isfinite(horizon), "option horizon", to_string(horizon),
          "must be > 0 seconds (0 = the spec's horizon)");
  require(hold >= 0.0 && std::isfinite(hold), "option hold", to_string(hold), "must be > 0 seconds (0 = Δt)");
  require(!zbar || *zbar > 0.0, "option zbar", zbar ? to_string(*zbar) : "", "the line-angle limit must be > 0 rad");
  // The one rule for ε (bisect, screen, worst, compare, simulate and the Python module alike).
  require<OptionError>(eps >= 0.0 && eps < 1.0, "option eps", core::significant(eps),
                       "the robustness margin ε must lie in [0, 1)", "default 0");
  require(rtol > 0.0 && atol > 0.0, "option rtol/atol", to_string(rtol) + "/" + to_string(atol),
          "CVODE tolerances must be > 0");
  require(batch_size >= 1 && batch_size <= 4096, "option batch", to_string(batch_size), "must be in 1 … 4096");
  const bool sampled = scenario_kind == ScenarioKind::kRandom ||
                       (scenario_kind == ScenarioKind::kProfile && profile == "scenario2");
  require<OptionError>(!sampled || scenarios >= 1, "option scenarios", to_string(scenarios),
                       "at least one scenario (Q ≥ 1)");
  require(scenario_kind != ScenarioKind::kProfile || !profile.empty(), "option profile", "''",
          "a profile name (step, scenario1, scenario2) or a profile file is needed");
  require(scenario_kind != ScenarioKind::kFile || !scenarios_file.empty(), "option scenarios-file", "''",
          "a file name is needed");
}

std::vector<std::string> Problem::signal_names() {
  std::vector<std::string> names;
  for (const char* s : sim::kSignalNames) names.emplace_back(s);
  return names;
}

std::vector<int> Problem::active_channels() const {
  if (!channels.empty()) return channels;
  std::vector<int> all(static_cast<std::size_t>(build.model.channels()));
  for (std::size_t c = 0; c < all.size(); ++c) all[c] = static_cast<int>(c);
  return all;
}

std::vector<int> Problem::disturbed_buses() const {
  const sim::LureModel& md = build.model;
  std::vector<int> buses;
  for (int c : active_channels()) buses.push_back(c < md.m ? md.gen_buses[c] : md.load_buses[c - md.m]);
  return buses;
}

std::unique_ptr<Checker> Problem::make_checker() const {
  return std::make_unique<Checker>(build.model, *program, *scenarios, check);
}

TrajectoryResult simulate(const Problem& pb, long scenario, double mu, const std::atomic<bool>* stop) {
  if (scenario >= pb.Q)
    throw InputError("--scenario " + std::to_string(scenario) + ": the scenario set has only " + std::to_string(pb.Q) +
                     " scenarios (0 … " + std::to_string(pb.Q - 1) + ")");
  // The whole trajectory is kept (f and RoCoF per generator, z_max, w per channel, per sample):
  // a horizon whose trajectory cannot fit is an error that names the sizes, never bad_alloc.
  const auto& md = pb.build.model;
  const double values = static_cast<double>(pb.steps + 1) * (2.0 * md.m + 1.0 + md.channels());
  require_memory(8.0 * values, "the trajectory of " + std::to_string(pb.steps) + " steps (horizon " +
                                   core::significant(pb.horizon, 6) + " s at dt = " +
                                   core::significant(pb.dt, 6) + " s)",
                 "use a shorter --horizon or a larger --dt");
  CheckOptions co = pb.check;
  co.stop = stop;
  const Checker checker(pb.build.model, *pb.program, *pb.scenarios, co);
  TrajectoryResult r = simulate_trajectory(checker, sim::LaneJob{scenario, mu});
  if (r.verdict.interrupted()) throw core::Interrupted();
  return r;
}

namespace {

std::string hz(double v) { return core::significant(v); }

// F_ref of a spec (Hz), or nothing when it states no nominal frequency.
std::optional<double> spec_f_ref(const stl::Spec& spec) {
  const stl::Param* p = spec.find_param("F_ref");
  if (!p || p->unit != stl::TimeUnit::kSamples) return std::nullopt;
  return p->value;
}

// "uk (50 Hz), uk-paper (50 Hz), …": the presets and the frequency each was written for.
std::string presets_with_frequencies() {
  std::string list;
  for (const auto& name : stl::preset_names()) {
    const auto f = spec_f_ref(stl::load_spec(name));
    list += (list.empty() ? "" : ", ") + name + " (" + (f ? hz(*f) + " Hz" : "no F_ref") + ")";
  }
  return list;
}

// `--set F_ref=…` moves the limits a spec writes relative to F_ref and nothing else. A plain
// parameter within 20 % of the spec's own F_ref (uk's F_nadir = 49.2, ercot's F_ufls = 59.3) is
// almost certainly an absolute frequency that stays where it was: without a word, the moved spec
// would check, say, a 49.2 Hz nadir on a 60 Hz system, which never binds. Durations (a unit) and
// the parameters the user set too are not named.
std::optional<std::string> unmoved_frequencies_warning(const stl::Spec& as_written,
                                                       const stl::Spec& used) {
  const auto f_old = spec_f_ref(as_written), f_new = spec_f_ref(used);
  if (!f_old || !f_new || *f_old == *f_new) return std::nullopt;
  std::string names, example;
  for (const stl::Param& p : as_written.params) {
    const stl::Param* u = used.find_param(p.name);
    if (p.name == "F_ref" || p.unit != stl::TimeUnit::kSamples || !u || u->overridden ||
        std::abs(p.value - *f_old) > 0.2 * *f_old)
      continue;
    names += (names.empty() ? "" : ", ") + p.name + " = " + hz(p.value);
    if (example.empty()) example = "--set " + p.name + "=" + hz(p.value + (*f_new - *f_old));
  }
  if (names.empty()) return std::nullopt;
  return "F_ref was set to " + hz(*f_new) + " Hz, but the spec's " + names +
         " stay as written: they look like absolute frequencies (within 20 % of its own F_ref = " +
         hz(*f_old) + " Hz), so those limits did not move with F_ref; if they are frequencies, set "
         "them too (e.g. " + example + ")";
}

}  // namespace

std::string euler_decay_text(const sim::EulerStability& st) {
  std::ostringstream s;
  s.precision(3);
  const auto l = st.slowest_eigenvalue;
  s << "slowest-decaying mode λ = " << l.real() << (l.imag() != 0.0 ? " ± " : "")
    << (l.imag() != 0.0 ? hz(l.imag()) + "i" : std::string()) << " s⁻¹: Euler keeps "
    << 100.0 * st.decay_fraction << " % of its decay per step (|1 + λΔt| = " << st.euler_step_decay
    << " against e^(Re λ·Δt) = " << st.exact_step_decay << ")";
  return s.str();
}

std::string euler_decay_warning(const sim::EulerStability& st) {
  std::ostringstream s;
  s.precision(3);
  s << "forward Euler at dt = " << st.dt << " s is stable but not accurate: "
    << euler_decay_text(st) << ", so that mode dies out far too slowly in the discrete model; "
    << "dt <= " << st.dt_for_90_percent << " s keeps 90 % of its decay";
  return s.str();
}

std::string default_spec_name(double f_nominal) {
  for (const auto& name : stl::preset_names()) {
    const auto f = spec_f_ref(stl::load_spec(name));
    if (f && *f == f_nominal) return name;
  }
  throw InputError("no built-in spec is written for a nominal frequency of " + hz(f_nominal) +
                   " Hz (presets: " + presets_with_frequencies() +
                   "); give --spec FILE with a spec whose limits are in Hz of a " + hz(f_nominal) +
                   " Hz system and whose parameter F_ref is " + hz(f_nominal));
}

std::string default_spec_name(const ProblemOptions& options) {
  sim::Case kase = sim::load_case(options.case_name, options.sidecar);
  // Only the settings that change the nominal frequency matter here (spec parameters are not
  // case settings, and a spec is not known yet).
  for (const auto& [name, value] : options.settings)
    if (name == "f_nominal") sim::apply_setting(kase, name, value);
  return default_spec_name(kase.f_nominal);
}

Integrator recommended_integrator(const ProblemOptions& options) {
  sim::Case kase = sim::load_case(options.case_name, options.sidecar);
  // "auto" (an import that names none) is resolved by make_problem, on the model the problem will
  // have (the settings applied) at its step: choose_integrator, the rule of --integrator auto.
  if (kase.recommended_integrator == "auto") return Integrator::kAuto;
  try {
    return integrator_from_string(kase.recommended_integrator);
  } catch (const InputError& e) {
    throw InputError("case " + kase.name + " (" + kase.source + "): recommended_integrator: " +
                     e.what());
  }
}

void check_nominal_frequency(const stl::Spec& spec, std::string_view spec_label,
                             const sim::Case& kase) {
  const auto f_ref = spec_f_ref(spec);
  if (!f_ref || *f_ref == kase.f_nominal) return;
  std::string fix;
  try {
    fix = "use --spec " + default_spec_name(kase.f_nominal) + " (written for " +
          hz(kase.f_nominal) + " Hz), or a spec file for " + hz(kase.f_nominal) + " Hz";
  } catch (const InputError&) {
    fix = "no preset is written for " + hz(kase.f_nominal) + " Hz (presets: " +
          presets_with_frequencies() + "): give --spec FILE with limits for a " +
          hz(kase.f_nominal) + " Hz system and F_ref = " + hz(kase.f_nominal);
  }
  throw InputError("spec " + std::string(spec_label) + " is written for a nominal frequency of F_ref = " +
                   hz(*f_ref) + " Hz but case " + kase.name + " has f_nominal = " +
                   hz(kase.f_nominal) + " Hz; " + fix + " (--set F_ref=" + hz(kase.f_nominal) +
                   " re-centres only the limits the spec writes relative to F_ref: a what-if, not "
                   "that code's compliance; docs/specs.md)");
}

Problem make_problem(const ProblemOptions& options) {
  options.validate();
  Problem pb;
  pb.options = options;
  pb.options.stop = nullptr;  // used below only: the flag may not outlive this call
  if (pb.options.spec.empty()) pb.options.spec = default_spec_name(options);
  pb.kase = sim::load_case(options.case_name, options.sidecar);

  // Spec first (its parameter names decide where each --set goes), then the case settings.
  std::map<std::string, double> spec_params;
  const stl::Spec as_written = stl::load_spec(pb.options.spec);
  {
    std::vector<std::pair<std::string, double>> case_settings;
    for (const auto& [name, value] : options.settings) {
      if (as_written.find_param(name)) spec_params[name] = value;
      else case_settings.emplace_back(name, value);
    }
    if (options.zbar) spec_params["zbar"] = *options.zbar;
    for (const auto& [name, value] : case_settings) sim::apply_setting(pb.kase, name, value);
  }
  pb.spec = stl::load_spec(pb.options.spec, spec_params);
  pb.spec_label = pb.options.spec;
  check_nominal_frequency(pb.spec, pb.spec_label, pb.kase);
  if (auto w = unmoved_frequencies_warning(as_written, pb.spec)) pb.warnings.push_back(*w);
  for (const auto& w : pb.kase.warnings) pb.warnings.push_back(w);
  if (const std::string note = sim::scaling_note(pb.kase); !note.empty()) pb.notes.push_back(note);

  pb.build = sim::build_model(pb.kase);
  for (const auto& w : pb.build.warnings) pb.warnings.push_back(w);
  const sim::LureModel& md = pb.build.model;

  pb.dt = options.dt > 0.0 ? options.dt : pb.kase.recommended_dt;
  pb.stability = sim::euler_stability(md, pb.dt);
  if (options.integrator == Integrator::kAuto) {
    // The one rule (integrator_choice.hpp, docs/model.md "Which integrator"), stated in every
    // report: a request of --integrator auto, or a case that names no integrator.
    const IntegratorChoice ch = choose_integrator(md, pb.stability, nullptr, options.stop);
    pb.options.integrator = ch.integrator;
    pb.integrator_reason = ch.reason;
    std::ostringstream s;
    s.precision(3);
    s << "integrator auto: " << to_string(ch.integrator) << " at dt = " << pb.dt << " s, since " << ch.reason;
    s << "; --integrator chooses another";
    pb.notes.push_back(s.str());
  }
  if (pb.options.integrator == Integrator::kEuler && pb.stability.stable &&
      pb.stability.decay_fraction < 0.5)
    pb.warnings.push_back(euler_decay_warning(pb.stability));
  if (options.dt > 0.0 && options.dt != pb.kase.recommended_dt && options.hold == 0.0 &&
      options.scenario_kind == ScenarioKind::kRandom)
    pb.warnings.push_back(
        "--dt " + hz(options.dt) + " s differs from the case's recommended " +
        hz(pb.kase.recommended_dt) + " s and no --hold is given: w is redrawn every " +
        hz(options.dt) + " s instead of every " + hz(pb.kase.recommended_dt) +
        " s, a different disturbance process, so mu* changes with dt for that reason as well; "
        "--hold " + hz(pb.kase.recommended_dt) + " keeps the process of the recommended step");

  stl::CompileOptions co;
  co.dt = pb.dt;
  co.round_bounds = options.round_bounds;
  co.end = stl::EndMode::kStrict;
  const auto names = Problem::signal_names();
  {
    const stl::Program full = stl::Program::compile(pb.spec, names, co);
    const long spec_steps = full.horizon();
    if (options.horizon > 0.0) {
      const double n = options.horizon / pb.dt;
      // 2^32 steps (the random scenarios' own limit on hold intervals): beyond, lround overflows
      // and no simulation could finish anyway.
      if (!(n <= 4294967296.0))
        throw InputError("option horizon = " + core::significant(options.horizon, 6) + " s at dt = " +
                         core::significant(pb.dt, 6) + " s is " + core::significant(n, 6) +
                         " steps, more than 2^32; use a shorter --horizon or a larger --dt");
      pb.steps = std::lround(n);
      if (pb.steps < 1 || std::fabs(n - static_cast<double>(pb.steps)) > 1e-9 * std::max(1.0, n))
        throw InputError("option horizon = " + std::to_string(options.horizon) +
                         " s: must be a positive whole multiple of dt = " + std::to_string(pb.dt) + " s");
    } else {
      pb.steps = std::max(1L, spec_steps);
    }
    if (pb.steps < spec_steps) {
      // docs/method.md §5: a horizon shorter than the spec's clips every window at the last sample.
      co.end = stl::EndMode::kTruncate;
      pb.clipped = full.clipped_operators(pb.steps + 1);
      std::string list;
      for (const auto& c : pb.clipped) list += (list.empty() ? "" : ", ") + c;
      pb.warnings.push_back("the horizon " + std::to_string(pb.steps * pb.dt) +
                            " s is shorter than the spec's " + std::to_string(spec_steps * pb.dt) +
                            " s: windows are clipped at the last sample (empty always → +inf, "
                            "empty eventually → −inf) in: " + list);
    }
  }
  pb.program = std::make_unique<stl::Program>(stl::Program::compile(pb.spec, names, co));
  pb.horizon = static_cast<double>(pb.steps) * pb.dt;

  pb.hold_steps = options.hold > 0.0 ? sim::hold_steps_from_seconds(options.hold, pb.dt) : 1;
  if (!options.buses.empty())
    pb.channels = sim::channels_from_buses(options.buses, md.gen_buses, md.load_buses);

  switch (options.scenario_kind) {
    case ScenarioKind::kRandom: {
      sim::RandomScenarioOptions ro;
      ro.seed = options.seed;
      ro.hold_steps = pb.hold_steps;
      ro.active_channels = pb.channels;
      ro.channels = md.channels();
      ro.steps = pb.steps;
      pb.scenarios = sim::make_random_scenarios(ro, options.scenarios);
      break;
    }
    case ScenarioKind::kFile:
      pb.scenarios = options.scenario_array
                         ? sim::scenarios_from_array(*options.scenario_array, md.channels(), pb.steps,
                                                     options.allow_unbounded)
                         : sim::read_scenarios_file(options.scenarios_file, md.channels(), pb.steps,
                                                    options.allow_unbounded);
      break;
    case ScenarioKind::kProfile: {
      if (sim::is_profile_file(options.profile)) {
        if (!options.buses.empty())
          throw InputError("--buses: the profile file " + options.profile +
                           " names its buses in its header; drop --buses");
        const sim::ProfileFile file = sim::read_profile_file(options.profile);
        pb.scenarios = sim::make_profile_source(file, pb.dt, pb.steps, md.gen_buses, md.load_buses);
        pb.channels = sim::channels_from_buses(file.buses, md.gen_buses, md.load_buses);
        break;
      }
      sim::ProfileOptions po;
      po.dt = pb.dt;
      po.steps = pb.steps;
      po.channels = md.channels();
      po.active_channels = pb.channels;
      po.seed = options.seed;
      pb.scenarios = sim::make_profile(options.profile, po);
      break;
    }
  }
  pb.Q = pb.scenarios->count();
  // The `scenario2` family is unbounded (one member per draw): a run takes Q of them.
  if (options.scenario_kind == ScenarioKind::kProfile && options.profile == "scenario2")
    pb.Q = std::min(pb.Q, options.scenarios);

  pb.check.integrator = pb.options.integrator;
  pb.check.eps = options.eps;
  pb.check.euler.dt = pb.dt;
  pb.check.euler.steps = pb.steps;
  pb.check.euler.batch_size = options.batch_size;
  pb.check.euler.allow_unstable = options.allow_unstable;
  pb.check.cvode.rtol = options.rtol;
  pb.check.cvode.atol = options.atol;
  pb.check.hold_steps = pb.hold_steps;
  // --verbose (apps/log.hpp): what was assembled, before the long run starts.
  spdlog::debug("problem: case '{}' ({} generator buses, {} other buses, {} lines, {} states), "
                "spec '{}', dt = {} s, {} steps ({} s), Q = {} scenarios, integrator {}",
                options.case_name, md.m, md.n, md.lines, md.nx, pb.spec_label, pb.dt, pb.steps,
                pb.horizon, pb.Q, to_string(pb.options.integrator));
  return pb;
}

std::unique_ptr<sim::ScenarioSource> make_validation_scenarios(const Problem& pb, long count) {
  if (pb.options.scenario_kind == ScenarioKind::kFile) {
    const std::string& vf = pb.options.validation_file;
    if (vf.empty())
      throw InputError("--validate with --scenarios-file needs --validate-file FILE: fresh scenarios from the "
                       "process that produced " + pb.options.scenarios_file +
                       " (nadir's generator draws i.i.d. uniform ones, another distribution)");
    std::error_code ec;
    if (std::filesystem::equivalent(vf, pb.options.scenarios_file, ec))
      throw InputError("--validate-file " + vf + " is the scenarios file itself: validation needs scenarios the "
                       "search has not seen");
    auto src = sim::read_scenarios_file(vf, pb.build.model.channels(), pb.steps, pb.options.allow_unbounded);
    if (src->count() < count)
      throw InputError("--validate " + std::to_string(count) + " needs that many scenarios but " + vf +
                       " holds " + std::to_string(src->count()));
    return src;
  }
  sim::RandomScenarioOptions ro;
  // Same key, another stream: a disjoint part of the Philox counter space, so the validation
  // scenarios never coincide with scenarios of this run (or of any run with the same seed).
  ro.seed = pb.options.seed;
  ro.stream = sim::kStreamValidation;
  ro.hold_steps = pb.hold_steps;
  ro.active_channels = pb.channels;
  ro.channels = pb.build.model.channels();
  ro.steps = pb.steps;
  return sim::make_random_scenarios(ro, count);
}

}  // namespace nadir::engine
