#pragma once
// The Lur'e form of the structure-preserving swing + governor model (docs/method.md §2):
//
//   ẋ = A x + B_v v + B_u u,   v = sin(φ* + z) − sin φ* − diag(cos φ*) z,
//   z = C_z x (line-angle deviations, rad),   y = C_y x (generator speed deviations, rad/s).
//
// State x = [δ_G − δ_G*, δ̇_G, δ_L − δ_L*, p − p*] (3m + n entries with governors; SMIB: 2).
// Disturbance u = [u_G; u_L] in per unit of the case base, m + n channels.
// The model is immutable once built; simulators keep their own workspaces.
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace nadir::sim {

struct LureModel {
  std::string name;         ///< case name, e.g. "ieee9"
  int m = 0;                ///< generator buses (G), frequency signals f_1..f_m
  int n = 0;                ///< other buses (L) with dynamics (damping D_L)
  int lines = 0;            ///< lines ℓ, entries of z and v
  int nx = 0;               ///< states
  bool governor = true;     ///< false for SMIB (no governor state p)
  std::vector<int> gen_buses;   ///< external bus ids of the G-buses, size m (docs/method.md §1 order)
  std::vector<int> load_buses;  ///< external bus ids of the L-buses, size n
  Eigen::MatrixXd A;        ///< nx × nx
  Eigen::MatrixXd B_v;      ///< nx × lines
  Eigen::MatrixXd B_u;      ///< nx × (m + n)
  Eigen::MatrixXd C_z;      ///< lines × nx
  Eigen::MatrixXd C_y;      ///< m × nx
  Eigen::VectorXd phi_star; ///< lines, equilibrium line angles φ* = Eᵀδ* (rad), all |φ*| < π/2
  double base_mva = 100.0;  ///< MVA base of the per-unit system (μ = 1 is base_mva MW per channel)
  double f_s = 10.0;        ///< per-unit scaling frequency (Hz), ω_s = 2π f_s (docs/method.md §2)
  double f_nominal = 50.0;  ///< nominal frequency (Hz): the signal f = f_nominal + y/2π
  double recommended_dt = 0.005;  ///< the case's recommended Euler step (s)
  // Added by the model builder (model.hpp); hand-built models may leave them empty.
  Eigen::VectorXd delta_star;  ///< m + n, equilibrium bus angles δ* [G; L] (rad, reference 0)
  Eigen::VectorXd P;           ///< m + n, net injections [G; L] at the equilibrium (pu, Σ = 0)

  int channels() const { return m + n; }
};

}  // namespace nadir::sim
