#include "nadir/report/risk.hpp"

#include <charconv>
#include <sstream>
#include "nadir/core/format.hpp"

namespace nadir::report {

namespace {
// Shortest text that reads back as exactly v.
std::string g17(double v) { return core::shortest(v); }
}  // namespace

std::string risk_text(const engine::RiskSummary& s, std::optional<double> target) {
  const std::string kind(engine::to_string(s.bound));
  std::string what = "Q = " + std::to_string(s.Q);
  if (s.bound == engine::BoundKind::kNonconvex) what += ", k = " + std::to_string(s.k);
  if (s.bound == engine::BoundKind::kDiscard) what += ", discard = " + std::to_string(s.discard);
  what += ", beta = " + g17(s.beta);
  std::ostringstream out;
  if (target) {
    out << "Q = " << s.Q << "\n"
        << "  smallest Q with eps <= " << g17(*target) << " under the " << kind << " bound (" << what
        << " gives eps = " << g17(s.eps) << ")\n";
  } else {
    out << "eps = " << g17(s.eps) << "\n"
        << "  " << kind << " bound, " << what << "\n";
  }
  out << "  With confidence 1 - beta = " << confidence_text(s.beta, g17(1.0 - s.beta), "-")
      << ", the probability that a fresh scenario violates the spec at the scenario "
         "solution is at most eps.\n"
      << "  Assumption: " << s.assumption << ".\n";
  return out.str();
}

Json risk_json(const engine::RiskSummary& s, std::optional<double> target) {
  Json j;
  j["Q"] = s.Q;
  j["assumption"] = s.assumption;
  j["beta"] = s.beta;
  j["bound"] = std::string(engine::to_string(s.bound));
  if (s.bound == engine::BoundKind::kDiscard) j["discard"] = s.discard;
  j["eps"] = s.eps;
  if (s.bound == engine::BoundKind::kNonconvex) j["k"] = s.k;
  j["status"] = "ok";
  if (target) j["target_eps"] = *target;
  return j;
}

Json risk_error_json(const std::string& status, const std::string& error) {
  Json j;
  j["error"] = error;
  j["status"] = status;
  return j;
}

}  // namespace nadir::report
