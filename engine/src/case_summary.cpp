#include "nadir/engine/case_summary.hpp"

#include <cmath>
#include <cstdio>

#include "nadir/sim/case_io.hpp"
#include "nadir/sim/error.hpp"

namespace nadir::engine {

sim::Case load_case(const CaseOptions& options) {
  sim::Case c = sim::load_case(options.case_name, options.sidecar);
  for (const auto& s : options.settings) sim::apply_setting(c, s);
  return c;
}

CaseSummary summarise_case(sim::Case kase, const CaseOptions& options) {
  double load_scale_set = 1.0;
  for (const auto& s : options.settings)
    if (s.rfind("load_scale=", 0) == 0) load_scale_set *= std::stod(s.substr(11));
  CaseSummary out;
  try {
    out.build = sim::build_model(kase);
  } catch (const sim::NoEquilibriumError& e) {
    if (load_scale_set != 1.0 && std::isfinite(e.max_load_scale)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.4g", e.max_load_scale * load_scale_set);
      throw sim::InputError(std::string(e.what()) + ", i.e. load_scale " + buf + " of the case as loaded");
    }
    throw;
  }
  out.dt = options.dt > 0.0 ? options.dt : kase.recommended_dt;
  out.stability = sim::euler_stability(out.build.model, out.dt);
  try {
    out.advice = sim::step_advice(out.build.model, advice_options(out.dt));
  } catch (const sim::InputError& e) {
    out.advice_error = e.what();  // the summary says so; the case itself is fine
  }
  out.recommended_integrator = kase.recommended_integrator;
  if (kase.recommended_integrator == "auto") {
    const IntegratorChoice ch =
        choose_integrator(out.build.model, out.stability, out.advice ? &*out.advice : nullptr);
    out.recommended_integrator = to_string(ch.integrator);
    out.integrator_reason = ch.reason;
  }
  out.kase = std::move(kase);
  return out;
}

}  // namespace nadir::engine
