#include "nadir/report/common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <sstream>

#include "nadir/core/format.hpp"
#include "nadir/version.hpp"

namespace nadir::report {

namespace {
std::string subformula_name(const engine::Problem& pb, int idx) {
  const auto& names = pb.program->subformula_names();
  if (idx >= 0 && idx < static_cast<int>(names.size())) return names[idx];
  return "spec";
}
}  // namespace

Json json_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return x;
}

std::string json_text(const Json& j) { return j.dump(2) + "\n"; }

Json with_warnings(Json j, const std::vector<std::string>& warnings) {
  Json& list = j["warnings"];
  if (list.is_null()) list = Json::array();
  for (const std::string& w : warnings)
    if (std::find(list.begin(), list.end(), w) == list.end()) list.push_back(w);
  return j;
}

std::string version_string() { return std::string(nadir::kVersion) + " (git " + nadir::kGitCommit + ")"; }

std::optional<int> generator_bus(const engine::Problem& pb, int index) {
  const auto& gb = pb.build.model.gen_buses;
  if (index < 0 || index >= static_cast<int>(gb.size())) return std::nullopt;
  return gb[static_cast<std::size_t>(index)];
}

Json generator_bus_json(const engine::Problem& pb, int index) {
  const auto bus = generator_bus(pb, index);
  return bus ? Json(*bus) : Json(nullptr);
}

Json binding_json(const engine::Problem& pb, const stl::Decision& d) {
  Json j;
  j["subformula"] = subformula_name(pb, d.subformula);
  j["generator_bus"] = generator_bus_json(pb, d.instance);
  if (d.sample >= 0) {
    j["time"] = static_cast<double>(d.sample) * pb.dt;
    j["sample"] = d.sample;
  } else {
    j["time"] = nullptr;
    j["sample"] = nullptr;
  }
  j["rho"] = json_number(d.rho);
  return j;
}

std::string binding_text(const engine::Problem& pb, const stl::Decision& d) {
  std::ostringstream s;
  s << "sub-formula '" << subformula_name(pb, d.subformula) << "'";
  if (const auto bus = generator_bus(pb, d.instance)) s << " at generator bus " << *bus;
  if (d.sample >= 0) s << ", t = " << static_cast<double>(d.sample) * pb.dt << " s";
  s << " (ρ = " << d.rho << ")";
  return s.str();
}

Json problem_json(const engine::Problem& pb) {
  const auto& md = pb.build.model;
  Json j;
  j["case"] = pb.kase.name;
  j["case_source"] = pb.kase.source;
  j["generators"] = md.m;
  j["gen_buses"] = md.gen_buses;
  j["load_buses"] = md.load_buses;
  j["base_mva"] = md.base_mva;
  j["f_nominal"] = md.f_nominal;
  j["f_s"] = md.f_s;
  j["dt"] = pb.dt;
  j["horizon"] = pb.horizon;
  j["steps"] = pb.steps;
  j["euler_spectral_radius"] = pb.stability.spectral_radius;
  j["max_stable_dt"] = pb.stability.max_stable_dt;
  j["euler_slowest_mode"] = {{"eigenvalue", {pb.stability.slowest_eigenvalue.real(), pb.stability.slowest_eigenvalue.imag()}},
                             {"decay_fraction", pb.stability.stable ? json_number(pb.stability.decay_fraction) : Json(nullptr)},
                             {"dt_for_90_percent", json_number(pb.stability.dt_for_90_percent)}};
  j["spec"] = pb.spec_label;
  j["eps"] = pb.options.eps;
  // What reproduces the run with the JSON alone: every --set in order, the
  // sidecar, z̄ and the scenario count.
  Json settings = Json::array();
  for (const auto& [name, value] : pb.options.settings) settings.push_back({{"name", name}, {"value", value}});
  j["settings"] = settings;
  j["dyn"] = pb.options.sidecar.empty() ? Json(nullptr) : Json(pb.options.sidecar);
  const auto params = pb.spec.param_values();
  const auto zbar = params.find("zbar");
  j["zbar"] = zbar != params.end() ? Json(zbar->second) : Json(nullptr);
  j["Q"] = pb.Q;
  j["allow_unstable"] = pb.options.allow_unstable;
  j["integrator"] = engine::to_string(pb.options.integrator);
  // Where --integrator auto (or a case naming none) chose it: why (also one of the notes).
  if (!pb.integrator_reason.empty()) j["integrator_reason"] = pb.integrator_reason;
  if (pb.options.integrator == engine::Integrator::kCvode) {
    j["rtol"] = pb.options.rtol;
    j["atol"] = pb.options.atol;
  }
  Json sc;
  switch (pb.options.scenario_kind) {
    case engine::ScenarioKind::kRandom:
      sc["kind"] = "random";
      sc["seed"] = pb.options.seed;
      break;
    case engine::ScenarioKind::kFile:
      sc["kind"] = "file";
      sc["file"] = pb.options.scenarios_file;
      sc["allow_unbounded"] = pb.options.allow_unbounded;
      break;
    case engine::ScenarioKind::kProfile:
      sc["kind"] = "profile";
      sc["profile"] = pb.options.profile;
      break;
  }
  sc["hold"] = static_cast<double>(pb.hold_steps) * pb.dt;
  sc["buses"] = pb.disturbed_buses();
  j["scenarios"] = sc;
  j["seed"] = pb.options.seed;
  j["version"] = version_string();
  j["warnings"] = pb.warnings;
  j["notes"] = pb.notes;
  return j;
}

std::string problem_text(const engine::Problem& pb) {
  const auto& md = pb.build.model;
  std::ostringstream s;
  s << "case " << pb.kase.name << ": " << md.m << " generator bus(es), " << md.n << " other bus(es), "
    << md.lines << " line(s), " << md.nx << " states\n";
  for (const auto& note : pb.notes) s << note << "\n";
  s << "Δt = " << pb.dt << " s (Euler spectral radius " << pb.stability.spectral_radius
    << ", stable below " << pb.stability.max_stable_dt << " s), horizon " << pb.horizon << " s ("
    << pb.steps << " steps), integrator " << engine::to_string(pb.options.integrator) << "\n";
  if (pb.options.integrator == engine::Integrator::kEuler && pb.stability.stable &&
      std::isfinite(pb.stability.decay_fraction))
    s << "  " << engine::euler_decay_text(pb.stability) << "\n";
  s << "spec " << pb.spec_label << " (ε = " << pb.options.eps << ")";
  return s.str();
}

std::string buses_text(const engine::Problem& pb) {
  const std::vector<int> buses = pb.disturbed_buses();
  if (buses.size() == 1) return "bus " + std::to_string(buses.front());
  if (pb.channels.empty()) return "all " + std::to_string(buses.size()) + " buses";
  std::string s = "buses ";
  for (std::size_t i = 0; i < buses.size(); ++i) s += (i ? "," : "") + std::to_string(buses[i]);
  return s;
}

std::string distribution_text(const engine::Problem& pb) {
  const auto& md = pb.build.model;
  std::ostringstream s;
  if (pb.options.scenario_kind == engine::ScenarioKind::kFile)
    return "the process that produced the scenarios in " + pb.options.scenarios_file +
           " (its scenarios taken as independent draws of it)";
  if (pb.options.scenario_kind == engine::ScenarioKind::kProfile) {
    if (pb.options.profile == "scenario2")
      return "the paper's Scenario 2 family (a loss a ~ U(0, 1] per bus recovering in stages, then "
             "a compensating injection b ~ U[0, 1)) on " + buses_text(pb);
    return "profile " + pb.options.profile + " on " + buses_text(pb);
  }
  s << "w i.i.d. uniform on [−1, 1] per hold interval of " << static_cast<double>(pb.hold_steps) * pb.dt
    << " s on ";
  if (pb.channels.empty()) {
    if (md.channels() == 1) {
      s << "its only bus, " << pb.disturbed_buses().front();
    } else {
      s << "all " << md.channels() << " buses";
    }
  } else {
    s << "buses ";
    const std::vector<int> buses = pb.disturbed_buses();
    for (std::size_t i = 0; i < buses.size(); ++i) s << (i ? "," : "") << buses[i];
  }
  return s.str();
}

Json disturbance_json(const engine::Problem& pb, const engine::DisturbanceSize& d) {
  Json j;
  j["kind"] = pb.options.scenario_kind == engine::ScenarioKind::kProfile
                  ? "profile " + pb.options.profile
                  : (pb.options.scenario_kind == engine::ScenarioKind::kFile ? "file" : "random");
  j["deterministic"] = engine::is_deterministic(pb);
  j["buses"] = d.buses;
  j["mw_per_bus"] = d.mw_per_bus;
  j["max_imbalance_mw"] = d.max_imbalance_mw;
  j["max_imbalance_time"] = d.max_imbalance_time;
  j["max_net_imbalance_mw"] = d.max_net_imbalance_mw;
  return j;
}

std::string disturbance_text(const engine::Problem& pb, const engine::DisturbanceSize& d) {
  std::ostringstream s;
  s << std::setprecision(7);
  const bool step = pb.options.scenario_kind == engine::ScenarioKind::kProfile &&
                    pb.options.profile == "step";
  if (step)
    s << "disturbance at μ*: a sustained loss of " << d.mw_per_bus << " MW at " << buses_text(pb);
  else
    s << "disturbance at μ*: up to " << d.mw_per_bus << " MW at "
      << (d.buses.size() > 1 ? "each of " : "") << buses_text(pb);
  if (d.buses.size() > 1 || !step)
    s << "; largest total imbalance Σ|u| = " << d.max_imbalance_mw << " MW (t = "
      << d.max_imbalance_time << " s), largest net imbalance |Σu| = " << d.max_net_imbalance_mw
      << " MW";
  return s.str();
}

Json metrics_json(const engine::Metrics& m) {
  Json j;
  j["dt"] = m.dt;
  j["samples"] = m.samples;
  j["rocof_definition"] = "max_abs_rocof: forward difference (f(k+1) - f(k))/dt; "
                          "max_abs_rocof_window: rocof_window(f, W) = (f(k) - f(k - W/dt))/W";
  j["rocof_window_s"] = m.rocof_window_s ? Json(*m.rocof_window_s) : Json(nullptr);
  Json arr = Json::array();
  for (const auto& g : m.per_generator) {
    Json r;
    r["bus"] = g.bus;
    r["nadir_hz"] = json_number(g.nadir_hz);
    r["t_nadir"] = g.t_nadir;
    r["zenith_hz"] = json_number(g.zenith_hz);
    r["t_zenith"] = g.t_zenith;
    r["max_abs_rocof"] = json_number(g.max_abs_rocof);
    r["t_max_abs_rocof"] = g.t_max_abs_rocof;
    r["f_end_hz"] = json_number(g.f_end_hz);
    r["max_abs_rocof_window"] = g.max_abs_rocof_window ? json_number(*g.max_abs_rocof_window)
                                                       : Json(nullptr);
    r["t_max_abs_rocof_window"] = g.t_max_abs_rocof_window;
    arr.push_back(std::move(r));
  }
  j["per_generator"] = arr;
  return j;
}

std::string metrics_text(const engine::Metrics& m) {
  std::ostringstream s;
  char line[220];
  const double W = m.rocof_window_s.value_or(0.0);
  std::snprintf(line, sizeof line, "  %-6s %11s %8s %12s %15s %8s %15s %11s\n", "bus", "nadir (Hz)",
                "t (s)", "zenith (Hz)", "|RoCoF| (Hz/s)", "t (s)", "window (Hz/s)", "f end (Hz)");
  s << line;
  // Fixed decimals while a value fits its column; beyond 10^9 (a diverged run, μ = 1e308) 7
  // significant digits, so that no row is cut short by the buffer or grows to 300 digits.
  auto cell = [](double x, int decimals, int width) {
    const std::string t = std::isfinite(x) && std::abs(x) < 1e9 ? core::fixed(x, decimals) : core::significant(x, 7);
    return std::string(t.size() < static_cast<std::size_t>(width) ? width - t.size() : 0, ' ') + t;
  };
  for (const auto& g : m.per_generator) {
    std::snprintf(line, sizeof line, "  %-6d", g.bus);
    s << line << ' ' << cell(g.nadir_hz, 6, 11) << ' ' << cell(g.t_nadir, 3, 8) << ' ' << cell(g.zenith_hz, 6, 12) << ' '
      << cell(g.max_abs_rocof, 5, 15) << ' ' << cell(g.t_max_abs_rocof, 3, 8) << ' '
      << cell(g.max_abs_rocof_window.value_or(std::nan("")), 5, 15) << ' ' << cell(g.f_end_hz, 6, 11) << '\n';
  }
  s << "  (|RoCoF|: largest forward difference over Δt = " << m.dt << " s; window: largest |f(t) − f(t − "
    << W << " s)|/" << W << " s, the rolling RoCoF of the grid codes)\n";
  return s.str();
}

std::string confidence_text(double beta, const std::string& shown, const std::string& minus) {
  if (std::strtod(shown.c_str(), nullptr) < 1.0) return shown;
  return "1 " + minus + " " + core::significant(beta, 3);
}

}  // namespace nadir::report
