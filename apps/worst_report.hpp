#pragma once
// The worst-case bracket (engine/worst.hpp) as report lines and JSON, shared by `nadir worst` and
// `nadir bisect --with-worst`.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "nadir/engine/problem.hpp"
#include "nadir/engine/worst.hpp"

namespace nadir::app {

struct WorstRun {
  engine::CertificateOptions certificate;
  engine::FalsifierOptions falsifier;
  bool falsify = true;
};

/// Both certificates and the falsifier for the problem (target μ: falsifier.target_mu).
engine::WorstSummary run_worst(const engine::Problem& pb, const WorstRun& run);

/// The table μ_cert(linear), μ_cert(Lur'e) ≤ robust μ ≤ μ_fals (and μ*_Q when given), one line each.
std::string worst_text(const engine::Problem& pb, const engine::WorstSummary& w, std::optional<double> mu_star_q,
                       long Q, bool falsified);
nlohmann::ordered_json worst_json(const engine::Problem& pb, const engine::WorstSummary& w, bool falsified);

}  // namespace nadir::app
