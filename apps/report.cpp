#include "report.hpp"

#include <iostream>
#include <sstream>

#include "nadir/version.hpp"
#include "output.hpp"

namespace nadir::app {

namespace {
std::string subformula_name(const engine::Problem& pb, int idx) {
  const auto& names = pb.program->subformula_names();
  if (idx >= 0 && idx < static_cast<int>(names.size())) return names[idx];
  return "spec";
}
}  // namespace

std::optional<int> generator_bus(const engine::Problem& pb, int index) {
  const auto& gb = pb.build.model.gen_buses;
  if (index < 0 || index >= static_cast<int>(gb.size())) return std::nullopt;
  return gb[static_cast<std::size_t>(index)];
}

nlohmann::ordered_json generator_bus_json(const engine::Problem& pb, int index) {
  const auto bus = generator_bus(pb, index);
  return bus ? nlohmann::ordered_json(*bus) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json binding_json(const engine::Problem& pb, const stl::Decision& d) {
  nlohmann::ordered_json j;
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

nlohmann::ordered_json problem_json(const engine::Problem& pb) {
  const auto& md = pb.build.model;
  nlohmann::ordered_json j;
  j["case"] = pb.kase.name;
  j["case_source"] = pb.kase.source;
  j["generators"] = md.m;
  j["gen_buses"] = md.gen_buses;
  j["load_buses"] = md.load_buses;
  j["base_mva"] = md.base_mva;
  j["dt"] = pb.dt;
  j["horizon"] = pb.horizon;
  j["steps"] = pb.steps;
  j["euler_spectral_radius"] = pb.stability.spectral_radius;
  j["max_stable_dt"] = pb.stability.max_stable_dt;
  j["spec"] = pb.spec_label;
  j["eps"] = pb.options.eps;
  j["integrator"] = engine::to_string(pb.options.integrator);
  if (pb.options.integrator == engine::Integrator::kCvode) {
    j["rtol"] = pb.options.rtol;
    j["atol"] = pb.options.atol;
  }
  nlohmann::ordered_json sc;
  switch (pb.options.scenario_kind) {
    case engine::ScenarioKind::kRandom:
      sc["kind"] = "random";
      sc["seed"] = pb.options.seed;
      break;
    case engine::ScenarioKind::kFile:
      sc["kind"] = "file";
      sc["file"] = pb.options.scenarios_file;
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
  j["version"] = std::string(nadir::kVersion) + " (git " + nadir::kGitCommit + ")";
  j["warnings"] = pb.warnings;
  return j;
}

std::string problem_text(const engine::Problem& pb) {
  const auto& md = pb.build.model;
  std::ostringstream s;
  s << "case " << pb.kase.name << ": " << md.m << " generator bus(es), " << md.n << " other bus(es), "
    << md.lines << " line(s), " << md.nx << " states\n";
  s << "Δt = " << pb.dt << " s (Euler spectral radius " << pb.stability.spectral_radius
    << ", stable below " << pb.stability.max_stable_dt << " s), horizon " << pb.horizon << " s ("
    << pb.steps << " steps), integrator " << engine::to_string(pb.options.integrator) << "\n";
  s << "spec " << pb.spec_label << " (ε = " << pb.options.eps << ")";
  return s.str();
}

void print_warnings(const engine::Problem& pb) {
  for (const auto& w : pb.warnings) std::cerr << "nadir: warning: " << w << "\n";
}

}  // namespace nadir::app
