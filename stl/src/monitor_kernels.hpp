#pragma once
// Internal: the monitor's lane kernels, contiguous loops over n columns that the compiler
// vectorises (for the machine's vector width when the build uses -march=native, NADIR_NATIVE).
// They are defined out of line on purpose (monitor_kernels.cpp): with `__restrict` parameters GCC
// if-converts and vectorises them, which it does not always do once they are inlined into the
// monitor's loops. No FMA (the stl target has -ffp-contract=off), so they round exactly like the
// offline evaluator.
namespace nadir::stl::detail {

/// o = c + w·x
void k_affine(double* __restrict o, const double* __restrict x, double c, double w, int n);
/// o = o + w·x
void k_affine_add(double* __restrict o, const double* __restrict x, double w, int n);
/// As k_affine / k_affine_add for the last term of a predicate: a NaN result (a diverged
/// simulation, or inf − inf) becomes −∞, a violation.
void k_affine_nan(double* __restrict o, const double* __restrict x, double c, double w, int n);
void k_affine_add_nan(double* __restrict o, const double* __restrict x, double w, int n);
/// o = min(a, b) / max(a, b), elementwise.
void k_min2(double* __restrict o, const double* __restrict a, const double* __restrict b, int n);
void k_max2(double* __restrict o, const double* __restrict a, const double* __restrict b, int n);
/// o = min(o, a) / max(o, a), elementwise.
void k_min(double* __restrict o, const double* __restrict a, int n);
void k_max(double* __restrict o, const double* __restrict a, int n);
/// Running min / max with the origin of the extreme: acc, ao updated with value v of origin
/// `org`. Strict comparison: the earliest origin wins ties.
void k_fold_min(double* __restrict acc, long* __restrict ao, const double* __restrict v, long org,
                int n);
void k_fold_max(double* __restrict acc, long* __restrict ao, const double* __restrict v, long org,
                int n);

}  // namespace nadir::stl::detail
