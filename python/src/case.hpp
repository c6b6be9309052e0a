#pragma once
// The Python-side case: what Case.load was given (so that every run rebuilds its problem exactly
// as the command line does from --case/--dyn/--set) and the summary it loaded.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "nadir/engine/case_summary.hpp"

namespace nadir::python {

struct PyCase {
  std::string name;                                      ///< built-in name or path
  std::string sidecar;                                   ///< --dyn
  std::vector<std::pair<std::string, double>> settings;  ///< --set, in order
  double dt = 0.0;                                       ///< the step checked (0: the case's)
  std::shared_ptr<const engine::CaseSummary> summary;
};

/// nadir.Model: a view of the summary's model build (kept alive by `owner`).
struct PyModel {
  std::shared_ptr<const engine::CaseSummary> owner;
  const sim::ModelBuild* b = nullptr;
};

}  // namespace nadir::python
