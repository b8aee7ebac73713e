#include "transfer/basis_change.hh"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace cmg::transfer {

DofLayout same_mesh_layout(const MortarCoupling& c, int n_mesh_nodes, int block_size) {
  DofLayout l;
  l.n_nodes = n_mesh_nodes;
  l.block_size = block_size;
  l.slave_node = c.slave().mesh_node;
  l.master_node = c.master().mesh_node;
  return l;
}

DofLayout stacked_layout(const MortarCoupling& c, int n_slave_mesh_nodes, int n_master_mesh_nodes, int block_size) {
  DofLayout l;
  l.n_nodes = n_slave_mesh_nodes + n_master_mesh_nodes;
  l.block_size = block_size;
  l.slave_node = c.slave().mesh_node;
  for (int p : c.master().mesh_node) l.master_node.push_back(n_slave_mesh_nodes + p);
  return l;
}

namespace {

// |W_pk| below this is round-off of D_SS⁻¹ (rows of W sum to 1).
constexpr double kDropTolerance = 1e-14;
// Columns of [M, −D_SB] solved at a time: bounds the dense work space.
constexpr int kColumnBlock = 256;

using ColMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

// D_SS⁻¹ by a sparse factorisation: LDLᵀ when D_SS is symmetric (standard
// basis without the crosspoint modification, or with it on parallelogram
// faces), otherwise LU, which the modification needs on general faces (its
// rows of D are mass rows plus shares of the rim nodes' rows).
class SlaveMassSolver {
 public:
  explicit SlaveMassSolver(const ColMatrix& Dss) {
    const ColMatrix asym = ColMatrix(Dss.transpose()) - Dss;
    const double scale = Dss.coeffs().cwiseAbs().maxCoeff();
    symmetric_ = asym.nonZeros() == 0 || asym.coeffs().cwiseAbs().maxCoeff() <= 1e-12 * scale;
    if (symmetric_) {
      ldlt_.compute(Dss);
      if (ldlt_.info() != Eigen::Success || (ldlt_.vectorD().array() <= 0).any())
        throw std::invalid_argument("MortarBasisChange: D_SS (standard basis) is not positive definite");
    } else {
      lu_.analyzePattern(Dss);
      lu_.factorize(Dss);
      if (lu_.info() != Eigen::Success)
        throw std::invalid_argument("MortarBasisChange: D_SS (standard basis) is singular: " + lu_.lastErrorMessage());
    }
  }

  /// Y = D_SS⁻¹ X, a block of columns at a time, calling keep(i, j, Y_ij)
  /// for the entries with |Y_ij| ≥ drop.
  template <class Keep>
  void solve(const ColMatrix& X, double drop, Keep&& keep) const {
    Eigen::MatrixXd y;
    for (int j0 = 0; j0 < X.cols(); j0 += kColumnBlock) {
      const int nc = std::min<int>(kColumnBlock, static_cast<int>(X.cols()) - j0);
      const Eigen::MatrixXd rhs = Eigen::MatrixXd(X.middleCols(j0, nc));
      if (symmetric_)
        y = ldlt_.solve(rhs);
      else
        y = lu_.solve(rhs);
      for (int j = 0; j < nc; ++j)
        for (int i = 0; i < y.rows(); ++i)
          if (y(i, j) != 0.0 && std::fabs(y(i, j)) >= drop) keep(i, j0 + j, y(i, j));
    }
  }

 private:
  bool symmetric_ = true;
  Eigen::SimplicialLDLT<ColMatrix> ldlt_;
  Eigen::SparseLU<ColMatrix> lu_;
};

}  // namespace

MortarBasisChange::MortarBasisChange(const MortarCoupling& c, const DofLayout& layout, Interface interface)
    : d_(layout.block_size) {
  const bool dual = c.options().basis == MultiplierBasis::dual;
  if (!dual && interface == Interface::contact)
    throw std::invalid_argument(
        "MortarBasisChange: the standard multiplier basis works for tied interfaces only: its D is not "
        "diagonal, so the weak non-penetration condition n_p·(D u_S - M u_M)_p <= g_p couples all slave nodes "
        "and does not decouple into one box per node; use the dual basis for contact");
  if (d_ < 1 || d_ > 3) throw std::invalid_argument("MortarBasisChange: block size not in 1..3");
  if (static_cast<int>(layout.slave_node.size()) != c.n_slave_nodes() ||
      static_cast<int>(layout.master_node.size()) != c.n_master_nodes())
    throw std::invalid_argument("MortarBasisChange: layout has " + std::to_string(layout.slave_node.size()) +
                                " slave / " + std::to_string(layout.master_node.size()) +
                                " master nodes, the coupling " + std::to_string(c.n_slave_nodes()) + " / " +
                                std::to_string(c.n_master_nodes()));
  auto check = [&](int node) {
    if (node < 0 || node >= layout.n_nodes)
      throw std::invalid_argument("MortarBasisChange: system node " + std::to_string(node) + " out of range [0, " +
                                  std::to_string(layout.n_nodes) + ")");
    return node;
  };
  const auto& has = c.has_multiplier();
  std::vector<char> row(layout.n_nodes, 0);
  for (int p = 0; p < c.n_slave_nodes(); ++p)
    if (has[p]) row[check(layout.slave_node[p])] = 1;

  // E = W ⊗ I_d; W: dual D_pp⁻¹ (M_pk on master columns, −D_pb on slave
  // columns b ≠ p), standard D_SS⁻¹ [M, −D_SB] (see the header).
  std::vector<Eigen::Triplet<double>> e;
  auto add = [&](int p, int col_node, double w) {
    if (row[col_node])
      throw std::invalid_argument("MortarBasisChange: system node " + std::to_string(col_node) +
                                  " is a constrained slave node and coupled to slave node " +
                                  std::to_string(c.slave().mesh_node.empty() ? p : c.slave().mesh_node[p]) +
                                  " (do the slave and master surfaces share nodes?)");
    const int r = layout.slave_node[p];
    for (int j = 0; j < d_; ++j) e.emplace_back(d_ * r + j, d_ * col_node + j, w);
  };
  const Matrix& D = c.D();
  const Matrix& M = c.M();
  if (dual) {
    for (int p = 0; p < c.n_slave_nodes(); ++p) {
      if (!has[p]) continue;
      const double dpp = c.d_diagonal()[p];
      nodes_.push_back(layout.slave_node[p]);
      normals_.push_back(c.normals()[p]);
      bound_.push_back(c.weighted_gap()[p] / dpp);
      for (Matrix::InnerIterator it(M, p); it; ++it) add(p, check(layout.master_node[it.col()]), it.value() / dpp);
      for (Matrix::InnerIterator it(D, p); it; ++it)
        if (it.col() != p) add(p, check(layout.slave_node[it.col()]), -it.value() / dpp);
    }
    w_entries_ = static_cast<long>(e.size()) / d_;
  } else {
    // Numbering: S = slave nodes with a multiplier (rows), C = master nodes,
    // then the slave nodes without a multiplier that D couples to.
    std::vector<int> s_of(c.n_slave_nodes(), -1), slave_of_s, b_of(c.n_slave_nodes(), -1), slave_of_b;
    for (int p = 0; p < c.n_slave_nodes(); ++p)
      if (has[p]) s_of[p] = static_cast<int>(slave_of_s.size()), slave_of_s.push_back(p);
    const int ns = static_cast<int>(slave_of_s.size()), nm = c.n_master_nodes();
    std::vector<Eigen::Triplet<double>> dss, x;
    for (int i = 0; i < ns; ++i) {
      const int p = slave_of_s[i];
      for (Matrix::InnerIterator it(M, p); it; ++it) x.emplace_back(i, static_cast<int>(it.col()), it.value());
      for (Matrix::InnerIterator it(D, p); it; ++it) {
        const int q = static_cast<int>(it.col());
        if (s_of[q] >= 0) {
          dss.emplace_back(i, s_of[q], it.value());
        } else {
          if (b_of[q] < 0) b_of[q] = static_cast<int>(slave_of_b.size()), slave_of_b.push_back(q);
          x.emplace_back(i, nm + b_of[q], -it.value());
        }
      }
    }
    ColMatrix Dss(ns, ns), X(ns, nm + static_cast<int>(slave_of_b.size()));
    Dss.setFromTriplets(dss.begin(), dss.end());
    X.setFromTriplets(x.begin(), x.end());
    if (ns > 0) {
      const SlaveMassSolver solver(Dss);
      solver.solve(X, kDropTolerance, [&](int i, int k, double w) {
        const int col = k < nm ? check(layout.master_node[k]) : check(layout.slave_node[slave_of_b[k - nm]]);
        add(slave_of_s[i], col, w);
      });
      // The bounds: n_p·(D_SS⁻¹ G)_p, with G the weighted gap vectors (the
      // dual case's g̃_p / D_pp).
      ColMatrix G(ns, 3);
      std::vector<Eigen::Triplet<double>> g;
      for (int i = 0; i < ns; ++i)
        for (int j = 0; j < 3; ++j) g.emplace_back(i, j, c.weighted_gap_vector()[slave_of_s[i]][j]);
      G.setFromTriplets(g.begin(), g.end());
      Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(ns, 3);
      solver.solve(G, 0.0, [&](int i, int j, double v) { Y(i, j) = v; });
      for (int i = 0; i < ns; ++i) {
        const int p = slave_of_s[i];
        const grid::Point& np = c.normals()[p];
        nodes_.push_back(layout.slave_node[p]);
        normals_.push_back(np);
        bound_.push_back(np[0] * Y(i, 0) + np[1] * Y(i, 1) + np[2] * Y(i, 2));
      }
    }
    w_entries_ = static_cast<long>(e.size()) / d_;
  }
  const int n = d_ * layout.n_nodes;
  E_.resize(n, n);
  E_.setFromTriplets(e.begin(), e.end());
  E_.makeCompressed();
  Et_ = E_.transpose();
  Et_.makeCompressed();
  Matrix I(n, n);
  I.setIdentity();
  T_ = I + E_;
  T_inv_ = I - E_;
  T_.makeCompressed();
  T_inv_.makeCompressed();
}

namespace {

/// Row-wise sparse accumulator: a dense value array plus the list of touched
/// columns. A touched column stays in the row even if its value cancels to
/// zero, so structural d×d blocks of the inputs stay full blocks.
class RowAccumulator {
 public:
  explicit RowAccumulator(long n) : value_(n, 0.0), mark_(n, 0) {}
  void add(int col, double v) {
    if (!mark_[col]) mark_[col] = 1, cols_.push_back(col);
    value_[col] += v;
  }
  void add_row(const Matrix& A, int row, double w) {
    for (Matrix::InnerIterator it(A, row); it; ++it) add(static_cast<int>(it.col()), w * it.value());
  }
  /// Appends the row (sorted) to the CSR arrays and resets.
  void flush(std::vector<int>& cols, std::vector<double>& vals) {
    std::sort(cols_.begin(), cols_.end());
    for (int c : cols_) {
      cols.push_back(c);
      vals.push_back(value_[c]);
      value_[c] = 0.0;
      mark_[c] = 0;
    }
    cols_.clear();
  }

 private:
  std::vector<double> value_;
  std::vector<char> mark_;
  std::vector<int> cols_;
};

/// The rows of `base` (compressed CSR), except those with changed(i),
/// whose new contents make_row(i) adds to `acc`. Written straight into the
/// result's storage: the changed rows (few: the interface) are computed
/// first and kept aside, then everything is copied once.
template <class Changed, class MakeRow>
Matrix rows_with_changes(const Matrix& base, long cols, RowAccumulator& acc, Changed changed, MakeRow make_row) {
  const long n = base.rows();
  const int* bp = base.outerIndexPtr();
  std::vector<int> side_ptr(1, 0), side_idx, side_row;
  std::vector<double> side_val;
  std::vector<long> count(n);
  for (long i = 0; i < n; ++i) {
    if (changed(i)) {
      make_row(i);
      acc.flush(side_idx, side_val);
      side_ptr.push_back(static_cast<int>(side_idx.size()));
      side_row.push_back(static_cast<int>(i));
      count[i] = side_ptr.back() - side_ptr[side_ptr.size() - 2];
    } else {
      count[i] = bp[i + 1] - bp[i];
    }
  }
  Matrix R(n, cols);
  long total = 0;
  for (long i = 0; i < n; ++i) total += count[i];
  if (total > std::numeric_limits<int>::max())
    throw std::length_error("MortarBasisChange: transformed matrix exceeds the int index range");
  R.resizeNonZeros(static_cast<Eigen::Index>(total));
  int* rp = R.outerIndexPtr();
  int* ri = R.innerIndexPtr();
  double* rv = R.valuePtr();
  rp[0] = 0;
  std::size_t next = 0;  // into side_row
  for (long i = 0; i < n; ++i) {
    rp[i + 1] = rp[i] + static_cast<int>(count[i]);
    if (next < side_row.size() && side_row[next] == i) {
      std::copy(side_idx.begin() + side_ptr[next], side_idx.begin() + side_ptr[next + 1], ri + rp[i]);
      std::copy(side_val.begin() + side_ptr[next], side_val.begin() + side_ptr[next + 1], rv + rp[i]);
      ++next;
    } else {
      std::copy(base.innerIndexPtr() + bp[i], base.innerIndexPtr() + bp[i + 1], ri + rp[i]);
      std::copy(base.valuePtr() + bp[i], base.valuePtr() + bp[i + 1], rv + rp[i]);
    }
  }
  return R;
}

}  // namespace

// Both products exploit T = I + E with E nonzero in the few slave rows only:
// rows that E does not touch are copied. (Eigen's general sparse products
// converted storage orders and took ~17 % of a whole solve on the 2D
// two-body Hertz example; these cost about one copy of A.)
Matrix MortarBasisChange::transform_matrix(const Matrix& A_in) const {
  if (A_in.rows() != T_.rows() || A_in.cols() != T_.rows())
    throw std::invalid_argument("MortarBasisChange::transform_matrix: size mismatch");
  Matrix compressed;
  if (!A_in.isCompressed()) compressed = A_in, compressed.makeCompressed();
  const Matrix& A = A_in.isCompressed() ? A_in : compressed;
  const long n = A.rows();
  // (AT)_k = A_k + Σ_s A_ks E_s; rows k without a slave column are A_k.
  // (TᵀAT)_i = (AT)_i + Σ_{s: E_si ≠ 0} E_si (AT)_s.
  auto is_slave = [&](int k) { return E_.outerIndexPtr()[k + 1] > E_.outerIndexPtr()[k]; };
  RowAccumulator acc(n);
  auto add_AT_row = [&](int k, double w) {
    for (Matrix::InnerIterator it(A, k); it; ++it) {
      const int s = static_cast<int>(it.col());
      acc.add(s, w * it.value());
      if (is_slave(s)) acc.add_row(E_, s, w * it.value());
    }
  };
  // The rows (AT)_s of the slave dofs, each needed by every master row it
  // couples to: computed once.
  std::vector<int> slave_index(n, -1), sptr(1, 0), sidx;
  std::vector<double> sval;
  for (long k = 0; k < n; ++k)
    if (is_slave(static_cast<int>(k))) {
      slave_index[k] = static_cast<int>(sptr.size()) - 1;
      add_AT_row(static_cast<int>(k), 1.0);
      acc.flush(sidx, sval);
      sptr.push_back(static_cast<int>(sidx.size()));
    }
  auto add_slave_AT_row = [&](int s, double w) {
    const int r = slave_index[s];
    for (int j = sptr[r]; j < sptr[r + 1]; ++j) acc.add(sidx[j], w * sval[j]);
  };
  auto changed = [&](long i) {
    if (Et_.outerIndexPtr()[i + 1] > Et_.outerIndexPtr()[i]) return true;
    for (Matrix::InnerIterator it(A, i); it; ++it)
      if (is_slave(static_cast<int>(it.col()))) return true;
    return false;
  };
  auto make_row = [&](long i) {
    if (slave_index[i] >= 0)
      add_slave_AT_row(static_cast<int>(i), 1.0);
    else
      add_AT_row(static_cast<int>(i), 1.0);
    for (Matrix::InnerIterator it(Et_, i); it; ++it) add_slave_AT_row(static_cast<int>(it.col()), it.value());
  };
  return rows_with_changes(A, n, acc, changed, make_row);
}

Matrix MortarBasisChange::transform_prolongation(const Matrix& P_in) const {
  if (P_in.rows() != T_.rows()) throw std::invalid_argument("MortarBasisChange::transform_prolongation: size mismatch");
  Matrix compressed;
  if (!P_in.isCompressed()) compressed = P_in, compressed.makeCompressed();
  const Matrix& P = P_in.isCompressed() ? P_in : compressed;
  // (T⁻¹P)_i = P_i − Σ_c E_ic P_c: only the slave rows change.
  RowAccumulator acc(P.cols());
  auto changed = [&](long i) { return E_.outerIndexPtr()[i + 1] > E_.outerIndexPtr()[i]; };
  auto make_row = [&](long i) {
    acc.add_row(P, static_cast<int>(i), 1.0);
    for (Matrix::InnerIterator it(E_, i); it; ++it) acc.add_row(P, static_cast<int>(it.col()), -it.value());
  };
  return rows_with_changes(P, P.cols(), acc, changed, make_row);
}

Matrix MortarBasisChange::transform_prolongation_columns(const Matrix& P) const {
  if (P.cols() != T_.rows())
    throw std::invalid_argument("MortarBasisChange::transform_prolongation_columns: size mismatch");
  // P T = P + P E; E has few rows (the slave dofs), so P E is cheap.
  Matrix R = P + Matrix(P * E_);
  R.makeCompressed();
  return R;
}

Vector MortarBasisChange::transform_rhs(const Vector& b) const { return T_.transpose() * b; }

Vector MortarBasisChange::to_transformed(const Vector& x) const { return T_inv_ * x; }

Vector MortarBasisChange::to_original(const Vector& x_tilde) const { return T_ * x_tilde; }

}  // namespace cmg::transfer
