// `nadir case`: load a case, apply --set overrides, build the Lur'e model, print a summary, the
// Euler stability of the chosen step and (--json) the whole model.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "nadir/sim/case_io.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/sim/model.hpp"
#include "nadir/sim/network.hpp"
#include "nadir/sim/stability.hpp"

namespace nadir::app {

namespace {

struct CaseArgs {
  std::string case_name = "ieee9";
  std::string dyn;
  double dt = 0.0;  // 0: the case's recommended step
  std::vector<std::string> sets;
  std::string json_path;
  std::string write_case;
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string complex_text(std::complex<double> l) {
  return fmt("%.6g", l.real()) + (l.imag() < 0 ? " - " : " + ") + fmt("%.6g", std::abs(l.imag())) + "i";
}

std::string ids(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? " " : "") + std::to_string(v[i]);
  return s.empty() ? "(none)" : s;
}

int run_case(const CaseArgs& a) {
  sim::Case c = sim::load_case(a.case_name, a.dyn);
  double load_scale_set = 1.0;
  for (const auto& s : a.sets) {
    // A malformed --set is a usage error (exit 2), as in simulate/bisect (problem_flags.cpp).
    const auto eq = s.find('=');
    char* end = nullptr;
    if (eq == std::string::npos || eq == 0)
      throw CLI::ValidationError("--set", "'" + s + "' is not NAME=VALUE (e.g. --set f_s=50)");
    const std::string value = s.substr(eq + 1);
    std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0')
      throw CLI::ValidationError("--set " + s.substr(0, eq), "'" + value + "' is not a number");
    sim::apply_setting(c, s);
    if (s.rfind("load_scale=", 0) == 0) load_scale_set *= std::stod(s.substr(11));
  }
  for (const auto& w : c.warnings) std::cerr << "nadir: warning: " << w << "\n";
  if (!a.write_case.empty()) sim::write_case_json(c, a.write_case);

  sim::ModelBuild b;
  try {
    b = sim::build_model(c);
  } catch (const sim::NoEquilibriumError& e) {
    if (load_scale_set != 1.0 && std::isfinite(e.max_load_scale))
      throw sim::InputError(std::string(e.what()) + ", i.e. load_scale " +
                            fmt("%.4g", e.max_load_scale * load_scale_set) + " of the case as loaded");
    throw;
  }
  for (const auto& w : b.warnings) std::cerr << "nadir: warning: " << w << "\n";
  const double dt = a.dt > 0.0 ? a.dt : c.recommended_dt;
  const sim::EulerStability st = sim::euler_stability(b.model, dt);
  const sim::LureModel& L = b.model;

  std::ostream& out = a.json_path == "-" ? std::cerr : std::cout;
  out << "case " << c.name << " (" << (c.source.empty() ? "?" : c.source) << ")\n";
  if (c.kind == sim::CaseKind::Smib) {
    out << "  single machine, infinite bus: M = " << c.smib.M << ", D = " << c.smib.D
        << ", p = " << c.smib.p << ", phi = " << c.smib.phi << " (model units)\n";
  } else {
    out << "  buses " << c.buses.size() << ", generators " << c.generators.size() << ", lines "
        << c.lines.size() << ", base " << c.base_mva << " MVA, f_s " << c.f_s << " Hz\n";
  }
  out << "  generator buses (m = " << L.m << "): " << ids(L.gen_buses) << "\n";
  out << "  load buses (n = " << L.n << "): " << ids(L.load_buses) << "\n";
  out << "  states " << L.nx << (L.governor ? " (with governors)" : " (no governor)")
      << ", lines " << L.lines << ", disturbance channels " << L.channels() << "\n";
  if (b.power_flow_run)
    out << "  AC power flow: " << b.power_flow_iterations << " Newton iterations, mismatch "
        << fmt("%.2e", b.power_flow_mismatch) << " pu\n";
  out << "  equilibrium residual " << fmt("%.2e", b.equilibrium_residual) << " pu ("
      << b.newton_iterations << " Newton iterations), max |phi*| " << fmt("%.4f", b.max_abs_phi)
      << " rad";
  if (b.max_phi_line >= 0 && b.max_phi_line < static_cast<int>(b.line_from.size()))
    out << " on line " << b.line_from[b.max_phi_line] << "->" << b.line_to[b.max_phi_line];
  out << "\n";
  if (c.kind == sim::CaseKind::Network)
    out << "  reference-bus injection " << fmt("%.6g", b.slack_injection) << " pu (case "
        << fmt("%.6g", b.slack_injection_case) << " pu; the lossless model carries no losses)\n";
  out << "  Euler dt " << dt << " s: spectral radius of I + dt A " << fmt("%.6f", st.spectral_radius)
      << (st.stable ? " (stable)" : " (UNSTABLE)") << ", largest stable dt "
      << fmt("%.6g", st.max_stable_dt) << " s (eigenvalue " << complex_text(st.dt_eigenvalue)
      << ")\n";
  if (!st.stable)
    std::cerr << "nadir: warning: forward Euler with dt = " << dt
              << " s is unstable (spectral radius " << fmt("%.4f", st.spectral_radius)
              << " >= 1); the largest stable dt is " << fmt("%.6g", st.max_stable_dt)
              << " s; simulation commands refuse this step unless overridden\n";

  if (!a.json_path.empty()) {
    nlohmann::ordered_json j = sim::to_json(b);
    j["dt"] = dt;
    j["euler_spectral_radius"] = st.spectral_radius;
    j["euler_stable"] = st.stable;
    j["max_stable_dt"] = st.max_stable_dt;
    j["limiting_eigenvalue"] = {st.dt_eigenvalue.real(), st.dt_eigenvalue.imag()};
    j["structural_zero_excluded"] = st.structural_zero_excluded;
    j["case"] = sim::to_json(c);
    if (a.json_path == "-") {
      std::cout << j.dump(1) << "\n";
    } else {
      std::ofstream f(a.json_path);
      if (!f) throw sim::InputError("cannot write '" + a.json_path + "'");
      f << j.dump(1) << "\n";
      if (!f) throw sim::InputError("cannot write '" + a.json_path + "'");
    }
  }
  return kExitOk;
}

}  // namespace

Runner add_case_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand("case", "Summarise a power-system case and its Lur'e model");
  auto a = std::make_shared<CaseArgs>();
  cmd->add_option("--case", a->case_name, "smib, ieee9, FILE.json (nadir case) or FILE.m (MATPOWER)")
      ->capture_default_str();
  cmd->add_option("--dyn", a->dyn, "JSON sidecar with dynamic data (H, D_G, T, R, D_L, f_s)");
  cmd->add_option("--dt", a->dt, "Euler step to check, s (default: the case's recommended step)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--set", a->sets, "Override a parameter, NAME=VALUE (repeatable), e.g. f_s=50, "
                                    "load_scale=1.2, H@2=3.0")
      ->allow_extra_args(false);
  cmd->add_option("--json", a->json_path, "Write the whole model as JSON to PATH ('-': stdout)");
  cmd->add_option("--write-case", a->write_case, "Save the case (after --set) as a nadir JSON case");
  return [a] { return run_case(*a); };
}

}  // namespace nadir::app
