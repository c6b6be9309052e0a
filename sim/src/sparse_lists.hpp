#pragma once
// Compressed sparse lists of a small dense matrix, by row (CSR) or by column (CSC), shared by the
// Euler simulator's step and the CVODE right-hand side. Exact zeros are skipped: the network
// matrices are sparse (each line touches two buses, B_v and C_z have two entries per line).
#include <vector>

#include <Eigen/Dense>

namespace nadir::sim::detail {

/// Entries of row (or column) r are index[k], value[k] for k in [ptr[r], ptr[r+1]), in
/// increasing index order.
struct SparseLists {
  std::vector<int> ptr;
  std::vector<int> index;
  std::vector<double> value;
};

inline SparseLists by_rows(const Eigen::MatrixXd& M) {
  SparseLists s;
  s.ptr.push_back(0);
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      if (M(i, j) != 0.0) {
        s.index.push_back(static_cast<int>(j));
        s.value.push_back(M(i, j));
      }
    }
    s.ptr.push_back(static_cast<int>(s.index.size()));
  }
  return s;
}

inline SparseLists by_columns(const Eigen::MatrixXd& M) { return by_rows(M.transpose()); }

}  // namespace nadir::sim::detail
