// The monitor's lane kernels (monitor_kernels.hpp): plain loops the compiler vectorises.
#include "monitor_kernels.hpp"

#include "program_data.hpp"

namespace nadir::stl::detail {

[[gnu::noinline]] void k_affine(double* __restrict o, const double* __restrict x, double c,
                                double w, int n) {
#pragma GCC ivdep
  for (int l = 0; l < n; ++l) o[l] = c + w * x[l];
}

[[gnu::noinline]] void k_affine_add(double* __restrict o, const double* __restrict x, double w,
                                    int n) {
#pragma GCC ivdep
  for (int l = 0; l < n; ++l) o[l] = o[l] + w * x[l];
}

[[gnu::noinline]] void k_affine_nan(double* __restrict o, const double* __restrict x, double c,
                                    double w, int n) {
#pragma GCC ivdep
  for (int l = 0; l < n; ++l) {
    const double r = c + w * x[l];
    o[l] = r != r ? -kInf : r;
  }
}

[[gnu::noinline]] void k_affine_add_nan(double* __restrict o, const double* __restrict x,
                                        double w, int n) {
#pragma GCC ivdep
  for (int l = 0; l < n; ++l) {
    const double r = o[l] + w * x[l];
    o[l] = r != r ? -kInf : r;
  }
}

[[gnu::noinline]] void k_min2(double* __restrict o, const double* __restrict a,
                              const double* __restrict b, int n) {
#pragma GCC ivdep
  for (int l = 0; l < n; ++l) o[l] = b[l] < a[l] ? b[l] : a[l];
}

[[gnu::noinline]] void k_max2(double* __restrict o, const double* __restrict a,
                              const double* __restrict b, int n) {
#pragma GCC ivdep
  for (int l = 0; l < n; ++l) o[l] = b[l] > a[l] ? b[l] : a[l];
}

[[gnu::noinline]] void k_min(double* __restrict o, const double* __restrict a, int n) {
#pragma GCC ivdep
  for (int l = 0; l < n; ++l) o[l] = a[l] < o[l] ? a[l] : o[l];
}

[[gnu::noinline]] void k_max(double* __restrict o, const double* __restrict a, int n) {
#pragma GCC ivdep
  for (int l = 0; l < n; ++l) o[l] = a[l] > o[l] ? a[l] : o[l];
}

[[gnu::noinline]] void k_fold_min(double* __restrict acc, long* __restrict ao,
                                  const double* __restrict v, long org, int n) {
#pragma GCC ivdep
  for (int l = 0; l < n; ++l) {
    const bool m = v[l] < acc[l];
    acc[l] = m ? v[l] : acc[l];
    ao[l] = m ? org : ao[l];
  }
}

[[gnu::noinline]] void k_fold_max(double* __restrict acc, long* __restrict ao,
                                  const double* __restrict v, long org, int n) {
#pragma GCC ivdep
  for (int l = 0; l < n; ++l) {
    const bool m = v[l] > acc[l];
    acc[l] = m ? v[l] : acc[l];
    ao[l] = m ? org : ao[l];
  }
}

}  // namespace nadir::stl::detail
