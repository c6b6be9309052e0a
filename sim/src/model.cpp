// Case → equilibrium → Lur'e matrices (model.hpp).
#include "nadir/sim/model.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "nadir/sim/powerflow.hpp"
#include "nadir/core/format.hpp"

namespace nadir::sim {

namespace {

constexpr double kHalfPi = std::numbers::pi / 2.0;

std::string num(double v, int digits = 6) { return core::significant(v, digits); }

std::string case_label(const Case& c) { return c.source.empty() ? c.name : c.source; }

ModelBuild build_smib(const Case& c) {
  const SmibParams& s = c.smib;
  if (!(std::abs(s.p) < s.phi)) {
    const double limit = s.p != 0.0 ? s.phi / std::abs(s.p) : std::numeric_limits<double>::infinity();
    throw NoEquilibriumError(
        case_label(c) + ": no equilibrium: p = " + num(s.p) + " but phi = " + num(s.phi) +
            "; phi sin(delta*) = p needs |p| < phi for a stable operating point "
            "(|delta*| < pi/2); the largest load scaling that still has one is just below " +
            num(limit) + " (phi/|p|)",
        limit);
  }
  ModelBuild b;
  b.kind = CaseKind::kSmib;
  const double d = std::asin(s.p / s.phi);
  LureModel& L = b.model;
  L.name = c.name;
  L.m = 1;
  L.n = 0;
  L.lines = 1;
  L.nx = 2;
  L.governor = false;
  L.gen_buses = {1};
  L.A.resize(2, 2);
  L.A << 0.0, 1.0, -s.phi * std::cos(d) / s.M, -s.D / s.M;
  L.B_v.resize(2, 1);
  L.B_v << 0.0, -s.phi / s.M;
  L.B_u.resize(2, 1);
  L.B_u << 0.0, 1.0 / s.M;
  L.C_z.resize(1, 2);
  L.C_z << 1.0, 0.0;
  L.C_y.resize(1, 2);
  L.C_y << 0.0, 1.0;
  L.phi_star = Eigen::VectorXd::Constant(1, d);
  L.base_mva = c.base_mva;
  L.f_s = c.f_s;
  L.f_nominal = c.f_nominal;
  L.recommended_dt = c.recommended_dt;
  L.delta_star = Eigen::VectorXd::Constant(1, d);
  L.P = Eigen::VectorXd::Constant(1, s.p);
  b.delta_star = L.delta_star;
  b.P = L.P;
  b.V = Eigen::VectorXd::Ones(1);
  b.M = Eigen::VectorXd::Constant(1, s.M);
  b.D_G = Eigen::VectorXd::Constant(1, s.D);
  b.D_L.resize(0);
  b.Phi = Eigen::VectorXd::Constant(1, s.phi);
  b.line_from = {1};
  b.line_to = {2};  // the infinite bus: fixed angle 0, not a state
  b.E = Eigen::MatrixXd::Ones(1, 1);
  b.equilibrium_residual = std::abs(s.phi * std::sin(d) - s.p);
  b.newton_iterations = 0;  // closed form
  b.max_abs_phi = std::abs(d);
  b.max_phi_line = 0;
  b.slack_injection = -s.p;
  b.slack_injection_case = -s.p;
  return b;
}

ModelBuild build_network(const Case& c, const ModelOptions& o) {
  ModelBuild b;
  b.kind = CaseKind::kNetwork;
  validate_case(c, &b.warnings);
  const double ws = c.omega_s();
  const std::string who = case_label(c);

  // Model bus order: G-buses by first appearance in the generator table, then L-buses in
  // bus-table order (docs/method.md §1, decision "ordering").
  std::map<int, int> case_index;
  for (std::size_t i = 0; i < c.buses.size(); ++i) case_index[c.buses[i].id] = static_cast<int>(i);
  std::vector<int> order;  // model position → case bus index
  std::map<int, int> pos;  // bus id → model position
  std::vector<std::vector<const Generator*>> machines;
  for (const Generator& g : c.generators) {
    if (!pos.count(g.bus)) {
      pos[g.bus] = static_cast<int>(order.size());
      order.push_back(case_index[g.bus]);
      machines.emplace_back();
    }
    machines[pos[g.bus]].push_back(&g);
  }
  const int m = static_cast<int>(order.size());
  for (std::size_t i = 0; i < c.buses.size(); ++i)
    if (!pos.count(c.buses[i].id)) {
      pos[c.buses[i].id] = static_cast<int>(order.size());
      order.push_back(static_cast<int>(i));
    }
  const int nb = static_cast<int>(order.size());
  const int n = nb - m;
  const int nl = static_cast<int>(c.lines.size());

  // Parameters in model units, machines on one bus aggregated (inertias, dampings, droop gains
  // and set points add; T is the droop-weighted mean when the machines' T differ).
  b.M.resize(m);
  b.D_G.resize(m);
  if (c.governor) {
    b.T.resize(m);
    b.R_inv.resize(m);
  }
  Eigen::VectorXd P = Eigen::VectorXd::Zero(nb);
  for (int k = 0; k < m; ++k) {
    double M = 0.0, D = 0.0, rinv = 0.0, Tw = 0.0;
    bool same_T = true;
    for (const Generator* g : machines[k]) {
      M += 2.0 * g->H / ws;
      D += g->D_G / ws;
      if (c.governor) {
        const double ri = 1.0 / (g->R * ws);
        rinv += ri;
        Tw += ri * g->T;
        same_T = same_T && g->T == machines[k].front()->T;
      }
      P(k) += g->Pg;
    }
    // The frequency dependence of the bus's own load damps the machines' swing (D_L of a
    // generator bus, 0 in the paper's cases).
    b.M(k) = M;
    b.D_G(k) = D + c.buses[order[k]].D_L / ws;
    if (c.governor) {
      b.R_inv(k) = rinv;
      b.T(k) = same_T ? machines[k].front()->T : Tw / rinv;
      if (!same_T)
        b.warnings.push_back(who + ": bus " + std::to_string(machines[k].front()->bus) + " has " +
                             std::to_string(machines[k].size()) +
                             " machines with different governor T; the aggregate uses their "
                             "droop-weighted mean T = " + num(b.T(k)) + " s");
    }
    if (machines[k].size() > 1 && same_T)
      b.warnings.push_back(who + ": bus " + std::to_string(machines[k].front()->bus) + " has " +
                           std::to_string(machines[k].size()) +
                           " machines; aggregated into one (inertias, dampings and droop gains add)");
  }
  b.D_L.resize(n);
  for (int k = 0; k < n; ++k) b.D_L(k) = c.buses[order[m + k]].D_L / ws;
  for (int k = 0; k < nb; ++k) P(k) -= c.buses[order[k]].Pd;
  P /= c.base_mva;

  // Voltage magnitudes.
  Eigen::VectorXd Vcase(static_cast<Eigen::Index>(c.buses.size()));
  if (o.voltages == VoltageSource::kPowerFlow) {
    PowerFlowOptions pfo;
    pfo.tolerance = o.pf_tolerance;
    pfo.max_iterations = o.pf_max_iterations;
    const PowerFlowResult pf = solve_power_flow(c, pfo);
    b.power_flow_run = true;
    b.power_flow_iterations = pf.iterations;
    b.power_flow_mismatch = pf.mismatch;
    if (!pf.converged)
      throw NoEquilibriumError(who + ": no equilibrium: the AC power flow has no solution (" +
                                   pf.message +
                                   ", from the case's voltages and from a flat start); the load "
                                   "is likely beyond what the network can carry",
                               std::numeric_limits<double>::quiet_NaN());
    if (pf.flat_start)
      b.warnings.push_back(who + ": AC power flow converged only from a flat start (|V| = 1, angle 0)");
    Vcase = pf.Vm;
  } else {
    for (std::size_t i = 0; i < c.buses.size(); ++i)
      Vcase(static_cast<Eigen::Index>(i)) = o.voltages == VoltageSource::kFlat ? 1.0 : c.buses[i].Vm;
    if (o.voltages == VoltageSource::kCase)
      for (const Generator& g : c.generators) Vcase(case_index[g.bus]) = g.Vg;
  }
  b.V.resize(nb);
  for (int k = 0; k < nb; ++k) b.V(k) = Vcase(order[k]);

  // Lossless network: φ_ℓ = b_ℓ V_i V_j / τ_ℓ with b_ℓ = x/(r² + x²).
  b.E = Eigen::MatrixXd::Zero(nb, nl);
  b.Phi.resize(nl);
  b.line_from.resize(nl);
  b.line_to.resize(nl);
  for (int l = 0; l < nl; ++l) {
    const Line& ln = c.lines[l];
    const int i = pos[ln.from], j = pos[ln.to];
    b.E(i, l) = 1.0;
    b.E(j, l) = -1.0;
    const double sus = ln.x / (ln.r * ln.r + ln.x * ln.x);
    b.Phi(l) = sus * b.V(i) * b.V(j) / ln.tap;
    b.line_from[l] = ln.from;
    b.line_to[l] = ln.to;
  }

  // Balance (docs/method.md §1): the lossless network cannot carry the losses, so the reference
  // bus injects minus the sum of all others.
  int ref = -1;
  for (int k = 0; k < nb; ++k)
    if (c.buses[order[k]].type == BusType::kRef) ref = k;
  b.slack_injection_case = P(ref);
  P(ref) = 0.0;
  P(ref) = -P.sum();
  b.slack_injection = P(ref);
  b.P = P;

  EquilibriumOptions eo;
  eo.tolerance = o.eq_tolerance;
  eo.max_iterations = o.eq_max_iterations;
  const EquilibriumResult eq = solve_lossless_equilibrium(b.E, b.Phi, P, ref, eo);
  b.newton_iterations = eq.iterations;
  b.equilibrium_residual = eq.residual;
  if (!eq.converged)
    throw NoEquilibriumError(who + ": no equilibrium of the lossless network: " + eq.message +
                                 " (the load is likely too high for the network)",
                             std::numeric_limits<double>::quiet_NaN());
  b.delta_star = eq.delta;
  const Eigen::VectorXd phi_star = b.E.transpose() * b.delta_star;
  for (int l = 0; l < nl; ++l)
    if (std::abs(phi_star(l)) > b.max_abs_phi) {
      b.max_abs_phi = std::abs(phi_star(l));
      b.max_phi_line = l;
    }
  if (b.max_abs_phi >= kHalfPi) {
    const Line& ln = c.lines[b.max_phi_line];
    throw NoEquilibriumError(who + ": no stable equilibrium: the equilibrium found has |phi*| = " +
                                 num(b.max_abs_phi) + " rad >= pi/2 on line " +
                                 std::to_string(ln.from) + "->" + std::to_string(ln.to) +
                                 " (not a stable operating point; the load is too high)",
                             std::numeric_limits<double>::quiet_NaN());
  }

  // Lur'e matrices (docs/method.md §2). K = E Φ diag(cos φ*) Eᵀ, assembled line by line.
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nb, nb);
  for (int l = 0; l < nl; ++l) {
    const int i = pos[c.lines[l].from], j = pos[c.lines[l].to];
    const double w = b.Phi(l) * std::cos(phi_star(l));
    K(i, i) += w;
    K(j, j) += w;
    K(i, j) -= w;
    K(j, i) -= w;
  }
  const int gov = c.governor ? 1 : 0;
  const int nx = (2 + gov) * m + n;
  const int iw = m, iL = 2 * m, ip = 2 * m + n;
  LureModel& L = b.model;
  L.name = c.name;
  L.m = m;
  L.n = n;
  L.lines = nl;
  L.nx = nx;
  L.governor = c.governor;
  for (int k = 0; k < m; ++k) L.gen_buses.push_back(c.buses[order[k]].id);
  for (int k = m; k < nb; ++k) L.load_buses.push_back(c.buses[order[k]].id);
  L.A = Eigen::MatrixXd::Zero(nx, nx);
  L.B_v = Eigen::MatrixXd::Zero(nx, nl);
  L.B_u = Eigen::MatrixXd::Zero(nx, m + n);
  L.C_z = Eigen::MatrixXd::Zero(nl, nx);
  L.C_y = Eigen::MatrixXd::Zero(m, nx);
  for (int i = 0; i < m; ++i) {
    L.A(i, iw + i) = 1.0;
    for (int j = 0; j < m; ++j) L.A(iw + i, j) = -K(i, j) / b.M(i);
    for (int j = 0; j < n; ++j) L.A(iw + i, iL + j) = -K(i, m + j) / b.M(i);
    L.A(iw + i, iw + i) = -b.D_G(i) / b.M(i);
    if (gov) {
      L.A(iw + i, ip + i) = 1.0 / b.M(i);
      L.A(ip + i, iw + i) = -b.R_inv(i) / b.T(i);
      L.A(ip + i, ip + i) = -1.0 / b.T(i);
      L.B_u(ip + i, i) = 1.0 / b.T(i);
    } else {
      L.B_u(iw + i, i) = 1.0 / b.M(i);
    }
    L.C_y(i, iw + i) = 1.0;
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) L.A(iL + i, j) = -K(m + i, j) / b.D_L(i);
    for (int j = 0; j < n; ++j) L.A(iL + i, iL + j) = -K(m + i, m + j) / b.D_L(i);
    L.B_u(iL + i, m + i) = 1.0 / b.D_L(i);
  }
  for (int l = 0; l < nl; ++l) {
    for (int i = 0; i < m; ++i)
      if (b.E(i, l) != 0.0) {
        L.B_v(iw + i, l) = -b.E(i, l) * b.Phi(l) / b.M(i);
        L.C_z(l, i) = b.E(i, l);
      }
    for (int i = 0; i < n; ++i)
      if (b.E(m + i, l) != 0.0) {
        L.B_v(iL + i, l) = -b.E(m + i, l) * b.Phi(l) / b.D_L(i);
        L.C_z(l, iL + i) = b.E(m + i, l);
      }
  }
  L.phi_star = phi_star;
  L.base_mva = c.base_mva;
  L.f_s = c.f_s;
  L.f_nominal = c.f_nominal;
  L.recommended_dt = c.recommended_dt;
  L.delta_star = b.delta_star;
  L.P = b.P;
  return b;
}

}  // namespace

std::string_view to_string(VoltageSource v) {
  switch (v) {
    case VoltageSource::kPowerFlow: return "power-flow";
    case VoltageSource::kCase: return "case";
    case VoltageSource::kFlat: return "flat";
  }
  return "?";
}

std::optional<VoltageSource> voltage_source_from_string(std::string_view s) {
  if (s == "power-flow") return VoltageSource::kPowerFlow;
  if (s == "case") return VoltageSource::kCase;
  if (s == "flat") return VoltageSource::kFlat;
  return std::nullopt;
}

void ModelOptions::validate() const {
  using std::to_string;
  require(pf_tolerance > 0.0 && std::isfinite(pf_tolerance), "ModelOptions.pf_tolerance", num(pf_tolerance),
          "must be a positive number (pu); the default is 1e-11");
  require(pf_max_iterations >= 1, "ModelOptions.pf_max_iterations", to_string(pf_max_iterations),
          "must be at least 1; the default is 30");
  require(eq_tolerance > 0.0 && std::isfinite(eq_tolerance), "ModelOptions.eq_tolerance", num(eq_tolerance),
          "must be a positive number; the default is 1e-12");
  require(eq_max_iterations >= 1, "ModelOptions.eq_max_iterations", to_string(eq_max_iterations),
          "must be at least 1; the default is 50");
}

namespace {
// A value can pass its sign check and still overflow the model (f_s = 5e-324 Hz gives
// M = 2H/ω_s = inf): refuse such a model here, naming it, instead of failing later inside the
// eigenvalue solver with an internal error.
ModelBuild require_finite(ModelBuild b, const Case& c) {
  const LureModel& L = b.model;
  const std::pair<const Eigen::MatrixXd*, const char*> mats[] = {
      {&L.A, "A"}, {&L.B_v, "B_v"}, {&L.B_u, "B_u"}, {&L.C_z, "C_z"}, {&L.C_y, "C_y"}};
  for (const auto& [m, name] : mats)
    for (Eigen::Index i = 0; i < m->rows(); ++i)
      for (Eigen::Index j = 0; j < m->cols(); ++j)
        if (!std::isfinite((*m)(i, j))) {
          const std::string entry = num((*m)(i, j));  // "nan", "inf" or "-inf", never "-nan"
          throw InputError(case_label(c) + ": the model matrix " + name + " has the non-finite entry (" +
                           std::to_string(i) + ", " + std::to_string(j) + ") = " + entry +
                           ": some case value is outside any physical range (f_s = " + num(c.f_s, 6) +
                           " Hz, base_mva = " + num(c.base_mva, 6) + "); check H, D_G, D_L, R, T, x and --set");
        }
  return b;
}
}  // namespace

ModelBuild build_model(const Case& c, const ModelOptions& o) {
  o.validate();
  if (c.kind == CaseKind::kSmib) {
    validate_case(c);
    return require_finite(build_smib(c), c);
  }
  try {
    return require_finite(build_network(c, o), c);
  } catch (const NoEquilibriumError& e) {
    if (!o.search_max_load_scale) throw;
    // Bisection on the load scaling (loads and generation × s, as --set load_scale=s) for the
    // largest factor that still has a stable equilibrium: s = 0 (no flows) always has one.
    ModelOptions inner = o;
    inner.search_max_load_scale = false;
    auto ok = [&](double s) {
      Case t = c;
      apply_setting(t, "load_scale", s);
      try {
        (void)build_network(t, inner);
        return true;
      } catch (const NoEquilibriumError&) {
        return false;
      }
    };
    double lo = 0.0, hi = 1.0;
    while (hi - lo > 1e-4) {
      const double mid = 0.5 * (lo + hi);
      (ok(mid) ? lo : hi) = mid;
    }
    throw NoEquilibriumError(std::string(e.what()) +
                                 "; the largest load scaling of this case that still has a stable "
                                 "equilibrium is about " + num(lo, 4) +
                                 " (bisection on loads and generation, to 1e-4)",
                             lo);
  }
}

nlohmann::ordered_json matrix_to_json(const Eigen::MatrixXd& mat) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < mat.rows(); ++i) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index j = 0; j < mat.cols(); ++j) row.push_back(mat(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

namespace {
nlohmann::ordered_json vec(const Eigen::VectorXd& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}
}  // namespace

nlohmann::ordered_json to_json(const ModelBuild& b) {
  const LureModel& L = b.model;
  nlohmann::ordered_json j;
  j["name"] = L.name;
  j["kind"] = std::string(to_string(b.kind));
  j["base_mva"] = L.base_mva;
  j["f_s"] = L.f_s;
  j["omega_s"] = 2.0 * std::numbers::pi * L.f_s;
  j["f_nominal"] = L.f_nominal;
  j["recommended_dt"] = L.recommended_dt;
  j["m"] = L.m;
  j["n"] = L.n;
  j["lines"] = L.lines;
  j["nx"] = L.nx;
  j["channels"] = L.channels();
  j["governor"] = L.governor;
  j["gen_buses"] = L.gen_buses;
  j["load_buses"] = L.load_buses;
  j["parameters"] = nlohmann::ordered_json{
      {"M", vec(b.M)},         {"D_G", vec(b.D_G)},     {"T", vec(b.T)},
      {"R_inv", vec(b.R_inv)}, {"D_L", vec(b.D_L)},     {"Phi", vec(b.Phi)},
      {"line_from", b.line_from}, {"line_to", b.line_to}};
  j["V"] = vec(b.V);
  j["P"] = vec(b.P);
  j["delta_star"] = vec(b.delta_star);
  j["phi_star"] = vec(L.phi_star);
  j["max_abs_phi_star"] = b.max_abs_phi;
  j["equilibrium_residual"] = b.equilibrium_residual;
  j["newton_iterations"] = b.newton_iterations;
  j["power_flow"] = nlohmann::ordered_json{{"run", b.power_flow_run},
                                           {"iterations", b.power_flow_iterations},
                                           {"mismatch", b.power_flow_mismatch}};
  j["slack_injection"] = b.slack_injection;
  j["slack_injection_case"] = b.slack_injection_case;
  j["A"] = matrix_to_json(L.A);
  j["B_v"] = matrix_to_json(L.B_v);
  j["B_u"] = matrix_to_json(L.B_u);
  j["C_z"] = matrix_to_json(L.C_z);
  j["C_y"] = matrix_to_json(L.C_y);
  j["warnings"] = b.warnings;
  return j;
}

}  // namespace nadir::sim
