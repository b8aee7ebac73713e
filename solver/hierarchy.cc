#include "solver/hierarchy.hh"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/block_structure.hh"
#include "solver/cg.hh"
#include "solver/operator.hh"
#include "solver/smoothed_aggregation.hh"
#include "solver/timer.hh"

namespace cmg::solver {

namespace {

std::vector<int> all_rows(long n) {
  std::vector<int> rows(n);
  for (long i = 0; i < n; ++i) rows[i] = static_cast<int>(i);
  return rows;
}

// Blocks containing the given dofs, without duplicates (input need not be sorted).
std::vector<int> blocks_of(std::span<const int> dofs, int bs) {
  std::vector<int> blocks;
  blocks.reserve(dofs.size());
  for (int j : dofs) blocks.push_back(j / bs);
  std::sort(blocks.begin(), blocks.end());
  blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
  return blocks;
}

// Values of the single-level (L = 0) coarse matrix: the fine matrix with
// identity rows and columns at masked dofs, on the fine pattern.
void single_level_values(const Matrix& fine, const DofMask& mask, Matrix& M) {
  const int n = static_cast<int>(fine.rows());
  for (int i = 0; i < n; ++i)
    for (int k = fine.outerIndexPtr()[i]; k < fine.outerIndexPtr()[i + 1]; ++k) {
      const int j = fine.innerIndexPtr()[k];
      M.valuePtr()[k] = (mask[i] || mask[j]) ? (i == j ? 1.0 : 0.0) : fine.valuePtr()[k];
    }
}

// Adds the time until the end of its scope to `total`, on every return path.
struct AddElapsed {
  double& total;
  Clock::time_point t0 = Clock::now();
  ~AddElapsed() { total += seconds_since(t0); }
};

double max_abs_row_sum(const Matrix& P) {
  double m = 0.0;
  for (int i = 0; i < P.rows(); ++i) {
    double s = 0.0;
    for (int k = P.outerIndexPtr()[i]; k < P.outerIndexPtr()[i + 1]; ++k) s += std::fabs(P.valuePtr()[k]);
    m = std::max(m, s);
  }
  return m;
}

}  // namespace

const char* name(TruncationUpdate u) {
  switch (u) {
    case TruncationUpdate::incremental:
      return "incremental";
    case TruncationUpdate::rank_two:
      return "rank-two";
    case TruncationUpdate::dirty_rows:
      return "dirty-rows";
    case TruncationUpdate::full:
      return "full";
  }
  return "?";
}

GalerkinHierarchy::GalerkinHierarchy(const Matrix& fine, DofMask fixed, std::vector<Matrix> prolongations,
                                     int block_size, DirectSolverOptions coarse_options,
                                     const AlgebraicCoarsening& algebraic)
    : fine_(&fine),
      fixed_(std::move(fixed)),
      bs_(block_size),
      coarse_(coarse_options),
      stale_steps_(coarse_options.stale_factor_steps) {
  if (fine.rows() != fine.cols() || !fine.isCompressed())
    throw std::invalid_argument("GalerkinHierarchy: fine matrix must be square and compressed");
  if (block_size < 1 || block_size > 3 || fine.rows() % block_size != 0)
    throw std::invalid_argument("GalerkinHierarchy: block size " + std::to_string(block_size) +
                                " does not divide the matrix size " + std::to_string(fine.rows()));
  if (static_cast<long>(fixed_.size()) != fine.rows())
    throw std::invalid_argument("GalerkinHierarchy: fixed mask has " + std::to_string(fixed_.size()) +
                                " entries, matrix has " + std::to_string(fine.rows()) + " rows");
  const int L = static_cast<int>(prolongations.size());
  for (int l = L; l >= 1; --l) {
    const long rows_expected = l == L ? fine.rows() : prolongations[l].cols();
    const Matrix& P = prolongations[l - 1];
    if (P.rows() != rows_expected || P.cols() % block_size != 0)
      throw std::invalid_argument("GalerkinHierarchy: prolongation P_" + std::to_string(l) + " is " +
                                  std::to_string(P.rows()) + "x" + std::to_string(P.cols()) + ", expected " +
                                  std::to_string(rows_expected) + " rows");
  }
  products_.resize(L + 1);
  mask_.resize(L + 1);
  diag_pos_.resize(L + 1);
  diag_.resize(L + 1);
  marker_.resize(L + 1);
  mask_[L] = fixed_;
  marker_[L].assign(fine.rows(), 0);

  auto t0 = std::chrono::steady_clock::now();
  if (L > 0) {
    Matrix truncated = truncate_rows(prolongations[L - 1], fixed_);
    prolongations[L - 1].swap(truncated);  // (a sparse-matrix assignment would copy)
  }
  for (int l = L; l >= 1; --l) build_level(l, std::move(prolongations[l - 1]));
  add_algebraic_levels(algebraic);
  if (finest() == 0) {
    single_level_ = fine;
    single_level_values(fine, mask_[0], single_level_);
  }
  timings_.galerkin_seconds = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  for (int l = 0; l <= finest(); ++l) diag_[l] = BlockDiagonal(matrix(l), bs_, l == finest() ? &mask_[l] : nullptr);
  timings_.smoother_setup_seconds = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  const Matrix& A0 = finest() == 0 ? single_level_ : matrix(0);
  if (!coarse_.analyze(A0))
    throw std::runtime_error("GalerkinHierarchy: coarse grid analysis failed: " + coarse_.error());
  refactorize();
  timings_.factorization_seconds = seconds_since(t0);
  timings_.coarse_refactorizations = 0;  // counted from here on: the updates
  timings_.coarse_refactorization_seconds = 0.0;
}

// products_[l] = P_lᵀ A_l P_l, with the dead coarse dofs found and marked.
void GalerkinHierarchy::build_level(int l, Matrix&& P) {
  // Masked from the start: the dead dofs of level l (found one level up)
  // must not carry their artificial unit diagonal into level l − 1.
  products_[l] = GalerkinProduct(std::move(P), matrix(l), &mask_[l]);
  const Matrix& C = products_[l].result();
  const int nc = static_cast<int>(C.rows());
  mask_[l - 1].assign(nc, 0);
  marker_[l - 1].assign(nc, 0);
  diag_pos_[l - 1].resize(nc);
  for (int I = 0; I < nc; ++I) {
    const int* b = C.innerIndexPtr() + C.outerIndexPtr()[I];
    const int* e = C.innerIndexPtr() + C.outerIndexPtr()[I + 1];
    diag_pos_[l - 1][I] = static_cast<int>(std::lower_bound(b, e, I) - C.innerIndexPtr());
  }
  fix_dead_rows(l - 1, all_rows(nc));
}

// Smoothed-aggregation levels below the coarsest given one while it has
// more than max_coarsest_dofs dofs. The aggregation is computed on stand-
// alone copies first (each level needs the matrix of the one above), then
// the levels are shifted up and the products built as for mesh levels.
void GalerkinHierarchy::add_algebraic_levels(const AlgebraicCoarsening& algebraic) {
  if (algebraic.max_coarsest_dofs <= 0 || !algebraic.near_null) return;
  const Eigen::MatrixXd& B0 = *algebraic.near_null;
  const Matrix& top = finest() == 0 ? *fine_ : matrix(0);
  if (top.rows() <= algebraic.max_coarsest_dofs) return;
  if (B0.rows() != top.rows())
    throw std::invalid_argument("GalerkinHierarchy: near-null space has " + std::to_string(B0.rows()) +
                                " rows, the coarsest level " + std::to_string(top.rows()) + " dofs");
  std::vector<Matrix> P;  // P[0] maps below the coarsest given level
  Matrix A = top;
  DofMask dead = mask_[0];
  Eigen::MatrixXd B = B0;
  AggregationOptions aggregation = algebraic.aggregation;
  while (A.rows() > algebraic.max_coarsest_dofs && P.size() < 8) {
    AggregationLevel level = smoothed_aggregation(A, bs_, B, dead, aggregation);
    // Coarse matrices get denser: θ halves per level (Vaněk et al. 1996).
    aggregation.strength_threshold *= 0.5;
    // Too little coarsening (a graph with almost no edges) would only add cost.
    if (level.prolongation.cols() == 0 || level.prolongation.cols() > 0.7 * static_cast<double>(A.rows())) break;
    if (level.prolongation.cols() <= algebraic.max_coarsest_dofs) {  // the last: build_level multiplies
      P.emplace_back();
      P.back().swap(level.prolongation);
      break;
    }
    Matrix coarse = galerkin_product(level.prolongation, A);
    dead.assign(coarse.rows(), 0);
    for (int I = 0; I < coarse.rows(); ++I) {  // as fix_dead_rows: zero diagonal = zero function
      double& d = coarse.coeffRef(I, I);
      if (d == 0.0) {
        dead[I] = 1;
        d = 1.0;
      }
    }
    P.emplace_back();
    P.back().swap(level.prolongation);
    A.swap(coarse);
    B.swap(level.near_null);
  }
  const int k = static_cast<int>(P.size());
  if (k == 0) return;
  // Shift the given levels up by k (products_[0] is unused, so inserting at
  // the front shifts products_[l] to products_[l + k]); the products' row
  // masks point into mask_ and are set again.
  products_.insert(products_.begin(), k, GalerkinProduct());
  mask_.insert(mask_.begin(), k, DofMask());
  diag_pos_.insert(diag_pos_.begin(), k, std::vector<int>());
  diag_.insert(diag_.begin(), k, BlockDiagonal());
  marker_.insert(marker_.begin(), k, std::vector<unsigned char>());
  // (No truncation of P[0] at the fixed dofs when there are no mesh levels:
  // smoothed_aggregation already cut the rows at the mask it was given.)
  for (int l = k + 1; l <= finest(); ++l) products_[l].set_row_mask(&mask_[l]);
  for (int l = k; l >= 1; --l) build_level(l, std::move(P[k - l]));
  algebraic_levels_ = k;
}

const Matrix& GalerkinHierarchy::matrix(int l) const { return l == finest() ? *fine_ : products_[l + 1].result(); }

Matrix& GalerkinHierarchy::coarse_result(int l) { return products_[l + 1].result(); }

void GalerkinHierarchy::fix_dead_rows(int l, std::span<const int> rows) {
  // For SPD A, (P̂ᵀAP̂)_II = p̂_Iᵀ A p̂_I vanishes exactly when the truncated
  // coarse function p̂_I is zero: then its whole row is zero.
  double* values = coarse_result(l).valuePtr();
  for (int I : rows) {
    double& d = values[diag_pos_[l][I]];
    const bool dead = (d == 0.0);
    mask_[l][I] = dead;
    if (dead) d = 1.0;
  }
}

void GalerkinHierarchy::refactorize() {
  const AddElapsed add{timings_.coarse_refactorization_seconds};
  ++timings_.coarse_refactorizations;
  stale_ = false;
  const Matrix& A0 = finest() == 0 ? single_level_ : matrix(0);
  if (coarse_.factorize(A0)) return;
  // A singular A_0 = P̂ᵀ A P̂ (P̂ the composite prolongation with the fixed
  // and frozen rows cut) has two causes. Either the coarse basis functions
  // are linearly dependent on the few fine dofs still free — truncation
  // leaving almost everything frozen, or a coarse level with more dofs than
  // the finest has free ones (a coarse mesh that is all Dirichlet boundary):
  // then P̂c = 0 for the null vectors c, the coarse correction P̂ A_0⁺ r is
  // still well defined, and a small relative diagonal shift computes it up
  // to O(shift). Or the fine matrix itself is singular on the free dofs (a
  // floating body): then P̂c ≠ 0, and that is an error.
  Matrix shifted = A0;
  double max_diag = 0.0;
  for (int i = 0; i < shifted.rows(); ++i) max_diag = std::max(max_diag, std::fabs(shifted.coeff(i, i)));
  for (int i = 0; i < shifted.rows(); ++i) {
    double& d = shifted.coeffRef(i, i);
    d += 1e-8 * (d > 0 ? d : max_diag);
  }
  const std::string singular_error = coarse_.error();
  if (coarse_.factorize(shifted) && coarse_functions_dependent()) {
    ++timings_.regularized_coarse_factorizations;
    return;
  }
  if (coarse_.options().shift_indefinite) {  // a nonconvex model: any SPD coarse matrix will do
    for (double sigma = 1e-6; sigma <= 10.0; sigma *= 10.0) {
      for (int i = 0; i < shifted.rows(); ++i) {
        const double a = std::fabs(A0.coeff(i, i));
        shifted.coeffRef(i, i) = A0.coeff(i, i) + sigma * (a > 0 ? a : max_diag);
      }
      if (coarse_.factorize(shifted)) {
        ++timings_.regularized_coarse_factorizations;
        return;
      }
    }
  }
  throw std::runtime_error("coarse grid matrix (" + std::to_string(A0.rows()) +
                           " dofs) is singular or not positive definite; most likely the Dirichlet data do not fix "
                           "the body (a floating body, or rigid-body modes left free) [" +
                           singular_error + "]");
}

// Whether the near-null vectors of the coarsest matrix (found by inverse
// iteration with the shifted factorisation) vanish under the composite
// truncated prolongation, i.e. whether A_0 is singular only because the
// truncated coarse functions are linearly dependent.
bool GalerkinHierarchy::coarse_functions_dependent() const {
  const Matrix& A0 = finest() == 0 ? single_level_ : matrix(0);
  const long n = A0.rows();
  Vector c = Vector::Ones(n), next;
  for (long i = 0; i < n; ++i) c[i] += 0.37 * std::sin(1.0 + 7.0 * static_cast<double>(i));  // no special symmetry
  for (int it = 0; it < 3; ++it) {
    coarse_.solve(c, next);
    const double norm = next.lpNorm<Eigen::Infinity>();
    if (!(norm > 0) || !std::isfinite(norm)) return false;
    c = next / norm;
  }
  // The Rayleigh quotient tells whether c is a null vector at all: if A_0 c
  // is not small, the smallest eigenvalue is not zero and the factorisation
  // failed for another reason (indefinite data).
  const double a_norm = A0.cwiseAbs().sum() / static_cast<double>(n);
  if ((A0 * c).lpNorm<Eigen::Infinity>() > 1e-6 * a_norm) return false;
  Vector v = c, w;
  double p_norm = 1.0;  // ‖P̂‖∞ bound of the composite: the product of the levels'
  for (int l = 1; l <= finest(); ++l) {
    const Matrix& P = prolongation(l);
    w = P * v;
    p_norm *= std::max(1.0, max_abs_row_sum(P));
    for (long j = 0; j < w.size(); ++j)
      if (mask_[l][j]) w[j] = 0.0;  // rows of P̂_l that count as zero
    v.swap(w);
  }
  return v.lpNorm<Eigen::Infinity>() <= 1e-6 * p_norm;
}

void GalerkinHierarchy::support(int l, std::span<const int> fine_rows, std::vector<int>& coarse_rows) {
  const Matrix& P = prolongation(l);
  auto& mark = marker_[l - 1];
  coarse_rows.clear();
  for (int j : fine_rows)
    for (int p = P.outerIndexPtr()[j]; p < P.outerIndexPtr()[j + 1]; ++p) {
      const int I = P.innerIndexPtr()[p];
      if (!mark[I]) {
        mark[I] = 1;
        coarse_rows.push_back(I);
      }
    }
  for (int I : coarse_rows) mark[I] = 0;
}

void GalerkinHierarchy::recompute_all() {
  const int L = finest();
  for (int l = L; l >= 1; --l) {
    products_[l].update(matrix(l));
    const auto rows = all_rows(matrix(l - 1).rows());
    fix_dead_rows(l - 1, rows);
    diag_[l - 1].update_blocks(matrix(l - 1), blocks_of(rows, bs_), nullptr);
    timings_.rows_recomputed += static_cast<long>(rows.size());
  }
}

void GalerkinHierarchy::dirty_update(const std::vector<int>& changed, TruncationUpdate mode) {
  const int L = finest();
  if ((mode == TruncationUpdate::incremental || mode == TruncationUpdate::rank_two) &&
      incremental_update(changed, mode == TruncationUpdate::incremental))
    return;
  // A change of the truncation at fine dof m alters the terms P̂_mI A_mk P̂_kJ
  // for all A-neighbours k of m: the dirty coarse rows are the coarse support
  // of the A-neighbourhood of the changed dofs.
  std::vector<int> near, dirty;
  neighbourhood(L, changed, near);
  support(L, near, dirty);
  propagate_dirty(L, std::move(dirty));
}

void GalerkinHierarchy::neighbourhood(int l, std::span<const int> dofs, std::vector<int>& out) {
  const Matrix& A = matrix(l);
  auto& mark = marker_[l];
  for (int j : out) mark[j] = 1;
  for (int m : dofs)
    for (int k = A.outerIndexPtr()[m]; k < A.outerIndexPtr()[m + 1]; ++k) {
      const int j = A.innerIndexPtr()[k];
      if (!mark[j]) {
        mark[j] = 1;
        out.push_back(j);
      }
    }
  for (int j : out) mark[j] = 0;
}

// Entry visits of either way on level l, estimated from the mean row
// lengths (p̄ of P_l, c̄ its mean column length, r̄ of A_l, r̄_c of A_{l−1}):
// recomputing a row of A_{l−1} visits, for each of its c̄ children, a row of
// A_l and the P_l row of each entry; a carried change restricts its two
// vectors (p̄ per entry) and walks the rows of A_{l−1} under P̂ᵀu; a flip of
// the finest level first sums its row of A_l through P_l. The rank-two
// set-up of a level (the transpose positions) is bought once dirty rows
// there have cost as much (rent or buy): a solve of two iterations never
// pays for it, a long one does.
bool GalerkinHierarchy::dirty_rows_cheaper(int l, size_t n_dirty, const RankTwoChanges& changes, size_t n_flips) const {
  const Matrix& P = prolongation(l);
  const double p = static_cast<double>(P.nonZeros()) / static_cast<double>(P.rows());
  const double r = static_cast<double>(matrix(l).nonZeros()) / static_cast<double>(matrix(l).rows());
  const double rc = static_cast<double>(matrix(l - 1).nonZeros()) / static_cast<double>(matrix(l - 1).rows());
  double u_entries = 0.0;
  for (int t = 0; t < changes.size(); ++t) u_entries += changes.start[2 * t + 1] - changes.start[2 * t];
  const double setup = products_[l].change_setup_entries();
  const double spent = static_cast<size_t>(l) < dirty_entries_.size() ? dirty_entries_[l] : 0.0;
  const double carried =
      p * (static_cast<double>(changes.index.size()) + u_entries * p * rc + static_cast<double>(n_flips) * (r + rc)) +
      (spent < setup ? setup : 0.0);
  return static_cast<double>(n_dirty) * entries_per_dirty_row(l) < carried;
}

double GalerkinHierarchy::entries_per_dirty_row(int l) const {
  const Matrix& P = prolongation(l);
  const double p = static_cast<double>(P.nonZeros()) / static_cast<double>(P.rows());
  const double c = static_cast<double>(P.nonZeros()) / static_cast<double>(P.cols());
  return c * p * static_cast<double>(matrix(l).nonZeros()) / static_cast<double>(matrix(l).rows());
}

// Recomputes the given rows of A_{l−1} (from P_l and A_l), then the rows of
// the coarser levels they reach.
void GalerkinHierarchy::propagate_dirty(int l, std::vector<int> dirty) {
  std::vector<int> next;
  if (dirty_entries_.size() != products_.size()) dirty_entries_.assign(products_.size(), 0.0);
  for (; l >= 1 && !dirty.empty(); --l) {
    products_[l].update_rows(matrix(l), dirty);
    dirty_entries_[l] += static_cast<double>(dirty.size()) * entries_per_dirty_row(l);
    fix_dead_rows(l - 1, dirty);
    diag_[l - 1].update_blocks(matrix(l - 1), blocks_of(dirty, bs_), nullptr);
    timings_.rows_recomputed += static_cast<long>(dirty.size());
    if (l == 1) {
      coarsest_changed();
      break;
    }
    // Changed entries of A_{l−1} lie in dirty rows and columns only, so the
    // next dirty set is the coarse support of this one.
    support(l - 1, dirty, next);
    dirty.swap(next);
  }
}

// The coarse dofs of level l − 1 that the flips of level l revive or kill:
// a coarse dof is live while one of its children with a nonzero in its
// column of P_l is unmasked.
void GalerkinHierarchy::dead_transitions(int l, std::span<const int> flipped, std::vector<int>& revived,
                                         std::vector<int>& dying) {
  const Matrix& R = products_[l].restriction();
  const DofMask& dead = mask_[l - 1];
  std::vector<int> parents;
  support(l, flipped, parents);
  revived.clear();
  dying.clear();
  for (int I : parents) {
    bool live = false;
    for (int q = R.outerIndexPtr()[I]; q < R.outerIndexPtr()[I + 1] && !live; ++q)
      live = R.valuePtr()[q] != 0.0 && !mask_[l][R.innerIndexPtr()[q]];
    if (dead[I] && live)
      revived.push_back(I);
    else if (!dead[I] && !live)
      dying.push_back(I);
  }
}

// Every coarse matrix by rank-two updates (GalerkinProduct::update_mask_changes
// on the finest level, apply_changes below it): the truncation change of
// the fine dofs becomes changes Σ s (u vᵀ + v uᵀ + a u uᵀ) of A_{L−1}, which
// P̂ᵀ·P̂ carries down level by level. Dead coarse dofs cannot be found by an
// exact zero diagonal any more (the updates leave round-off), so they are
// counted: a coarse dof is dead when none of its children with a nonzero in
// its column of P is unmasked. A dof that dies gets its row and column
// zeroed exactly and the unit diagonal, and its mask set after the changes
// have passed it (with its new row, zero, masking it changes nothing below);
// one that comes back loses the unit diagonal before the changes build its
// row from zero, and is unmasked on the level below by update_mask_changes
// with that row. False if a product cannot update this way (an unsymmetric
// pattern of A_{L−1}): nothing changed then, and the caller uses dirty rows.
bool GalerkinHierarchy::incremental_update(const std::vector<int>& changed, bool choose) {
  const int L = finest();
  RankTwoChanges changes, next_changes;
  std::vector<int> flipped = changed, revived, dying, rows, touched, dirty;
  for (int l = L; l >= 1; --l) {
    GalerkinProduct& product = products_[l];
    DofMask& dead = mask_[l - 1];
    // Changed entries of A_l lie in rows and columns `touched` (the rows
    // the last level's changes reached, and the A_l-neighbours of the flips,
    // whose zeroed or rebuilt rows reach that far): dirty rows would
    // recompute their coarse support. Each change is carried down separately
    // while a dirty set shrinks with the level, so a large change (the
    // first truncation after a nested start) is cheaper by dirty rows below
    // some level; this level and those below then go that way.
    if (choose) {
      touched.swap(rows);
      neighbourhood(l, flipped, touched);
      support(l, touched, dirty);
      if (dirty_rows_cheaper(l, dirty.size(), changes, l == L ? changed.size() : 0)) {
        propagate_dirty(l, std::move(dirty));
        return true;
      }
    }
    dead_transitions(l, flipped, revived, dying);
    double* values = coarse_result(l - 1).valuePtr();
    for (int I : revived) values[diag_pos_[l - 1][I]] = 0.0;
    rows.clear();
    next_changes.clear();
    bool ok = true;
    if (l < L) ok = product.apply_changes(changes, flipped, rows, &next_changes);
    // Flips to masked on a coarse level change nothing more (the dof's row
    // is zero now); flips to unmasked add the dof's new row.
    std::vector<int> unmasked;
    if (l == L)
      unmasked = flipped;
    else
      for (int i : flipped)
        if (!mask_[l][i]) unmasked.push_back(i);
    if (ok) ok = product.update_mask_changes(matrix(l), unmasked, rows, &next_changes);
    if (!ok) {
      for (int I : revived) values[diag_pos_[l - 1][I]] = 1.0;
      if (l == L) return false;
      // Levels L−1..l are up to date; recompute the rest (not expected: a
      // symmetric A_{L−1} gives symmetric patterns below).
      propagate_dirty(l, all_rows(matrix(l - 1).rows()));
      return true;
    }
    for (int I : revived) dead[I] = 0;
    for (int I : dying) {
      product.zero_row_and_column(I);
      values[diag_pos_[l - 1][I]] = 1.0;
      dead[I] = 1;
    }
    std::vector<int> diagonal_rows = rows;  // dead transitions too, even where no value changed
    diagonal_rows.insert(diagonal_rows.end(), revived.begin(), revived.end());
    diagonal_rows.insert(diagonal_rows.end(), dying.begin(), dying.end());
    diag_[l - 1].update_blocks(matrix(l - 1), blocks_of(diagonal_rows, bs_), nullptr);
    timings_.rows_updated += static_cast<long>(rows.size());
    if (rows.empty() && revived.empty() && dying.empty()) return true;
    if (l == 1) {
      coarsest_changed();
      return true;
    }
    std::swap(changes, next_changes);
    flipped = revived;
    flipped.insert(flipped.end(), dying.begin(), dying.end());
  }
  return true;
}

void GalerkinHierarchy::set_truncation(const DofMask& frozen, TruncationUpdate mode) {
  const int L = finest();
  if (static_cast<long>(frozen.size()) != fine_->rows())
    throw std::invalid_argument("GalerkinHierarchy::set_truncation: mask has " + std::to_string(frozen.size()) +
                                " entries, expected " + std::to_string(fine_->rows()));
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> changed;
  DofMask& m = mask_[L];
  for (size_t j = 0; j < m.size(); ++j) {
    const char now = (fixed_[j] || frozen[j]) ? 1 : 0;
    if (now != m[j]) {
      m[j] = now;
      changed.push_back(static_cast<int>(j));
    }
  }
  if (changed.empty()) return;
  ++timings_.truncation_updates;
  diag_[L].update_blocks(*fine_, blocks_of(changed, bs_), &m);
  if (L == 0) {
    single_level_values(*fine_, m, single_level_);
    coarsest_changed();
  } else if (mode == TruncationUpdate::full) {
    recompute_all();
    coarsest_changed();
  } else {
    dirty_update(changed, mode);
  }
  timings_.truncation_seconds += seconds_since(t0);
}

void GalerkinHierarchy::update_fine_values() {
  const int L = finest();
  diag_[L] = BlockDiagonal(*fine_, bs_, &mask_[L]);
  if (L == 0) {
    single_level_values(*fine_, mask_[0], single_level_);
    refactorize();
  } else {
    recompute_all();
    refactorize();
  }
}

void GalerkinHierarchy::restrict_vector(int l, const Vector& r, Vector& rc) const {
  const Matrix& R = products_[l].restriction();
  const char* mask = mask_[l].data();
  const int nc = static_cast<int>(R.rows());
  if (rc.size() != nc) rc.resize(nc);
  const int* o = R.outerIndexPtr();
  const int* c = R.innerIndexPtr();
  const double* v = R.valuePtr();
  for (int I = 0; I < nc; ++I) {
    double s = 0.0;
    for (int k = o[I]; k < o[I + 1]; ++k)
      if (!mask[c[k]]) s += v[k] * r[c[k]];
    rc[I] = s;
  }
}

void GalerkinHierarchy::prolongate_add(int l, const Vector& xc, Vector& x) const {
  const Matrix& P = prolongation(l);
  const char* mask = mask_[l].data();
  const int n = static_cast<int>(P.rows());
  const int* o = P.outerIndexPtr();
  const int* c = P.innerIndexPtr();
  const double* v = P.valuePtr();
  for (int i = 0; i < n; ++i) {
    if (mask[i]) continue;
    double s = 0.0;
    for (int k = o[i]; k < o[i + 1]; ++k) s += v[k] * xc[c[k]];
    x[i] += s;
  }
}

void GalerkinHierarchy::coarsest_changed() {
  // With one level the coarse solve is the whole truncated problem and stays exact.
  if (stale_steps_ > 0 && coarse_.ok() && finest() > 0)
    stale_ = true;  // refactorised by coarse_correct() when the old factor no longer serves
  else
    refactorize();
}

// CG on A_0 c = r preconditioned by the factor of an earlier A_0 (before the
// last truncation changes). A change of the truncation alters A_0 in the
// rows of the few coarse functions that touch the changed fine dofs, so the
// preconditioned matrix is the identity plus a perturbation of low rank and
// CG needs about as many steps as that rank: a handful once the active set
// has settled, more than stale_factor_steps in the first iterations, where
// the factor is then renewed. False if CG did not reach the tolerance (or
// broke down on an indefinite A_0), with c undefined.
bool GalerkinHierarchy::stale_factor_solve(const Matrix& A0, const Vector& r, Vector& c) {
  // The old factor as CG's preconditioner (pcg stops on a breakdown too).
  struct OldFactor : Preconditioner {
    const DirectSolver& factor;
    explicit OldFactor(const DirectSolver& f) : factor(f) {}
    void apply(const Vector& res, Vector& z) override { factor.solve(res, z); }
  } old_factor(coarse_);
  const AddElapsed add{timings_.stale_coarse_seconds};
  ++timings_.stale_coarse_solves;
  c.setZero(r.size());
  CgOptions o;
  o.max_iterations = stale_steps_;
  o.tolerance = coarse_.options().stale_factor_tolerance;
  const SolveResult result = pcg(MatrixOperator(A0), r, c, &old_factor, o);
  timings_.stale_coarse_steps += result.iterations;
  return result.converged;
}

void GalerkinHierarchy::set_stale_factor_steps(int steps) {
  if (steps < 0) throw std::invalid_argument("GalerkinHierarchy::set_stale_factor_steps: negative");
  stale_steps_ = steps;
  if (steps == 0 && stale_) refactorize();
}

void GalerkinHierarchy::coarse_correct(const Vector& b, Vector& x) {
  const bool single = finest() == 0;
  const Matrix& A0 = single ? single_level_ : matrix(0);
  multiply(A0, x, coarse_r_);
  coarse_r_ = b - coarse_r_;
  if (single)
    for (long i = 0; i < coarse_r_.size(); ++i)
      if (mask_[0][i]) coarse_r_[i] = 0.0;
  bool solved = false;
  if (stale_) {
    solved = stale_factor_solve(A0, coarse_r_, coarse_c_);
    if (!solved) {
      refactorize();
      stale_ = false;
    }
  }
  if (!solved) coarse_.solve(coarse_r_, coarse_c_);
  x += coarse_c_;
}

}  // namespace cmg::solver
