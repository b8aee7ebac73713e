#include "transfer/detail/dual_basis.hh"

#include <Eigen/Cholesky>
#include <stdexcept>

namespace cmg::transfer {

bool dual_coefficients(const LocalMatrix& M, const LocalVector& d, LocalMatrix& A, double min_rcond) {
  const int n = static_cast<int>(M.rows());
  Eigen::LLT<LocalMatrix> llt(M);
  if (llt.info() != Eigen::Success || !(llt.rcond() > min_rcond)) return false;
  // A = D M⁻¹, and with M symmetric: Aᵀ = M⁻¹ D.
  const LocalMatrix At = llt.solve(LocalMatrix(d.asDiagonal()));
  A = At.transpose();
  return A.allFinite() && A.rows() == n;
}

LocalMatrix closed_form_dual_coefficients(grid::Shape s) {
  LocalMatrix A;
  switch (s) {
    case grid::Shape::line2:
      A.resize(2, 2);
      A << 2, -1, -1, 2;
      return A;
    case grid::Shape::tri3:
      A.resize(3, 3);
      A << 3, -1, -1, -1, 3, -1, -1, -1, 3;
      return A;
    case grid::Shape::quad4:
      A.resize(4, 4);
      A << 4, -2, 1, -2, -2, 4, -2, 1, 1, -2, 4, -2, -2, 1, -2, 4;
      return A;
    default:
      throw std::invalid_argument("closed_form_dual_coefficients: not a face shape");
  }
}

bool remove_boundary_multipliers(LocalMatrix& A, const char* on_boundary) {
  const int n = static_cast<int>(A.rows());
  int n_interior = 0;
  for (int k = 0; k < n; ++k) n_interior += on_boundary[k] ? 0 : 1;
  if (n_interior == 0) return false;
  if (n_interior == n) return true;
  Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, 4> sum =
      Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, 4>::Zero(n);
  for (int k = 0; k < n; ++k)
    if (on_boundary[k]) {
      sum += A.row(k);
      A.row(k).setZero();
    }
  for (int k = 0; k < n; ++k)
    if (!on_boundary[k]) A.row(k) += sum / n_interior;
  return true;
}

}  // namespace cmg::transfer
