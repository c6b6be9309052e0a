#include "nadir/report/case.hpp"

#include <cmath>
#include <complex>
#include <cstdio>
#include <sstream>

#include "nadir/engine/problem.hpp"
#include "nadir/sim/case_io.hpp"

namespace nadir::report {

namespace {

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

/// Case::imported as `nadir case` prints it: per file "  read from FILE:", then one line per
/// record type with what was read and used, and why the rest was not.
std::string import_text(const sim::Case& c) {
  std::string out, file;
  for (const sim::ImportCount& x : c.imported) {
    if (x.file != file || out.empty()) {
      file = x.file;
      out += "  read from " + file + ":\n";
    }
    out += "    " + x.record + ": " + std::to_string(x.read) + " read, " + std::to_string(x.used) + " used" +
           (x.note.empty() ? "" : " (" + x.note + ")") + "\n";
  }
  return out;
}

}  // namespace

std::string case_text(const engine::CaseSummary& cs) {
  const sim::Case& c = cs.kase;
  const sim::ModelBuild& b = cs.build;
  const sim::EulerStability& st = cs.stability;
  const sim::LureModel& L = b.model;
  std::ostringstream out;
  out << "case " << c.name << " (" << (c.source.empty() ? "?" : c.source) << ")\n";
  out << import_text(c);
  if (c.kind == sim::CaseKind::Smib) {
    out << "  single machine, infinite bus: M = " << c.smib.M << ", D = " << c.smib.D << ", p = " << c.smib.p
        << ", phi = " << c.smib.phi << " (model units)\n";
  } else {
    out << "  buses " << c.buses.size() << ", generators " << c.generators.size() << ", lines " << c.lines.size()
        << ", base " << c.base_mva << " MVA, f_nominal " << c.f_nominal << " Hz, f_s " << c.f_s << " Hz\n";
    if (const std::string note = sim::scaling_note(c); !note.empty()) out << "  " << note << "\n";
  }
  out << "  generator buses (m = " << L.m << "): " << ids(L.gen_buses) << "\n";
  out << "  load buses (n = " << L.n << "): " << ids(L.load_buses) << "\n";
  out << "  states " << L.nx << (L.governor ? " (with governors)" : " (no governor)") << ", lines " << L.lines
      << ", disturbance channels " << L.channels() << "\n";
  if (b.power_flow_run)
    out << "  AC power flow: " << b.power_flow_iterations << " Newton iterations, mismatch "
        << fmt("%.2e", b.power_flow_mismatch) << " pu\n";
  out << "  equilibrium residual " << fmt("%.2e", b.equilibrium_residual) << " pu (" << b.newton_iterations
      << " Newton iterations), max |phi*| " << fmt("%.4f", b.max_abs_phi) << " rad";
  if (b.max_phi_line >= 0 && b.max_phi_line < static_cast<int>(b.line_from.size()))
    out << " on line " << b.line_from[b.max_phi_line] << "->" << b.line_to[b.max_phi_line];
  out << "\n";
  if (c.kind == sim::CaseKind::Network)
    out << "  reference-bus injection " << fmt("%.6g", b.slack_injection) << " pu (case "
        << fmt("%.6g", b.slack_injection_case) << " pu; the lossless model carries no losses)\n";
  out << "  Euler dt " << cs.dt << " s: spectral radius of I + dt A " << fmt("%.6f", st.spectral_radius)
      << (st.stable ? " (stable)" : " (UNSTABLE)") << ", largest stable dt " << fmt("%.6g", st.max_stable_dt)
      << " s (eigenvalue " << complex_text(st.dt_eigenvalue) << ")\n";
  if (st.stable && std::isfinite(st.decay_fraction)) out << "  " << engine::euler_decay_text(st) << "\n";
  if (c.kind == sim::CaseKind::Network)
    out << "  recommended: dt " << c.recommended_dt << " s, integrator " << cs.recommended_integrator
        << (c.recommended_integrator == "auto" ? " (the case states none: Euler if it is stable and keeps half of "
                                                 "the slowest mode's decay per step at dt, else CVODE)"
                                               : "")
        << "\n";
  return out.str();
}

std::string case_stability_warning(const engine::CaseSummary& cs) {
  const sim::EulerStability& st = cs.stability;
  if (st.stable) {
    // Stable but inaccurate: the slowest mode keeps under half of its decay per step.
    if (std::isfinite(st.decay_fraction) && st.decay_fraction < 0.5) return engine::euler_decay_warning(st);
    return "";
  }
  std::ostringstream out;
  out << "forward Euler with dt = " << cs.dt << " s is unstable (spectral radius " << fmt("%.4f", st.spectral_radius)
      << " >= 1); the largest stable dt is " << fmt("%.6g", st.max_stable_dt)
      << " s; "
      << (cs.recommended_integrator == "cvode"
              ? "the case's recommended integrator is cvode, which simulation commands use unless "
                "--integrator euler is given (then they refuse this step unless overridden)"
              : "simulation commands refuse this step unless overridden");
  return out.str();
}

Json case_json(const engine::CaseSummary& cs) {
  const sim::EulerStability& st = cs.stability;
  Json j = sim::to_json(cs.build);
  j["f_nominal"] = cs.kase.f_nominal;  // Hz: f = f_nominal + Δω/2π
  j["f_s"] = cs.kase.f_s;              // Hz: the per-unit scaling ω_s = 2π·f_s
  j["dt"] = cs.dt;
  j["recommended_integrator"] = cs.recommended_integrator;  // "auto" resolved at dt
  j["euler_spectral_radius"] = st.spectral_radius;
  j["euler_stable"] = st.stable;
  j["max_stable_dt"] = st.max_stable_dt;
  j["limiting_eigenvalue"] = {st.dt_eigenvalue.real(), st.dt_eigenvalue.imag()};
  j["structural_zero_excluded"] = st.structural_zero_excluded;
  j["euler_slowest_mode"] = {{"eigenvalue", {st.slowest_eigenvalue.real(), st.slowest_eigenvalue.imag()}},
                             // Only a stable step has a decay fraction (unstable: |1 + λΔt| > 1).
                             {"decay_fraction", st.stable ? json_number(st.decay_fraction) : Json(nullptr)},
                             {"dt_for_90_percent", json_number(st.dt_for_90_percent)}};
  j["case"] = sim::to_json(cs.kase);
  if (!cs.kase.imported.empty()) {
    Json a = Json::array();
    for (const sim::ImportCount& x : cs.kase.imported)
      a.push_back(Json{{"file", x.file}, {"record", x.record}, {"read", x.read}, {"used", x.used}, {"note", x.note}});
    j["import"] = std::move(a);
  }
  return j;
}

}  // namespace nadir::report
