// Tiny dense SPD kernels (m ≤ 3) for the local problems of block Gauss-Seidel
// smoothers. Internal to solver/: no allocation, no Eigen expressions, so that
// they can run once per block inside a sweep.
#pragma once

#include <cmath>

namespace cmg::solver::small_dense {

/// Cholesky solve of the m×m SPD system M y = r (M row-major with stride m).
/// Returns false if M is not (numerically) positive definite.
inline bool solve_spd(int m, const double* M, const double* r, double* y) {
  double L[9] = {0}, z[3];
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j <= i; ++j) {
      double s = M[i * m + j];
      for (int k = 0; k < j; ++k) s -= L[i * 3 + k] * L[j * 3 + k];
      if (i == j) {
        if (!(s > 0.0) || !std::isfinite(s)) return false;
        L[i * 3 + i] = std::sqrt(s);
      } else {
        L[i * 3 + j] = s / L[j * 3 + j];
      }
    }
  }
  for (int i = 0; i < m; ++i) {
    double s = r[i];
    for (int k = 0; k < i; ++k) s -= L[i * 3 + k] * z[k];
    z[i] = s / L[i * 3 + i];
  }
  for (int i = m - 1; i >= 0; --i) {
    double s = z[i];
    for (int k = i + 1; k < m; ++k) s -= L[k * 3 + i] * y[k];
    y[i] = s / L[i * 3 + i];
  }
  return true;
}

/// Inverse of an m×m SPD matrix (row-major, stride m). False if not SPD.
inline bool invert_spd(int m, const double* M, double* inv) {
  for (int c = 0; c < m; ++c) {
    double e[3] = {0, 0, 0}, col[3];
    e[c] = 1.0;
    if (!solve_spd(m, M, e, col)) return false;
    for (int r = 0; r < m; ++r) inv[r * m + c] = col[r];
  }
  return true;
}

}  // namespace cmg::solver::small_dense
