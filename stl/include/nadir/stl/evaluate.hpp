#pragma once
// Offline robustness: the whole signal is known. O(n) per bounded always/eventually (van Herk /
// Gil-Werman) and per bounded until (block decomposition), regardless of window length.
#include <span>
#include <vector>

#include "nadir/stl/program.hpp"

namespace nadir::stl {

struct OfflineResult {
  double rho0 = 0;  ///< ρ(Ψ, 0)
  /// ρ(Ψ, k) for every sample k when asked: samples 0 … n−1 under kTruncate (windows clipped at
  /// the end), samples 0 … n−1−horizon under kStrict (only samples whose windows are complete).
  std::vector<double> rho;
  /// ρ(named sub-formula, 0) for each Program::subformula_names() entry.
  std::vector<double> subformula_rho0;
};

/// `samples` holds the signal values laid out [sample][signal] (row-major, num_signals per row, in
/// the order of Program::signal_names()). Throws InputError for a NaN value (naming signal and
/// sample), a size mismatch, no samples, or (kStrict) fewer than horizon()+1 samples.
OfflineResult evaluate(const Program& program, std::span<const double> samples, long num_samples,
                       bool all_samples = false);

}  // namespace nadir::stl
