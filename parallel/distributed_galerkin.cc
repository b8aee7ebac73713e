#include "parallel/distributed_galerkin.hh"

#include <petscmat.h>

#include <algorithm>
#include <stdexcept>

namespace cmg::parallel {
namespace {

/// The global column numbers and values of one owned row of a MATMPIAIJ read
/// by LocalRows.
struct RowView {
  const LocalRows& rows;
  PetscInt first_column;   // the first owned column
  const PetscInt* colmap;  // off-block column → global column
  template <class F>
  void for_each(int i, F&& f) const {
    for (PetscInt k = rows.start[i]; k < rows.start[i + 1]; ++k) f(first_column + rows.column[k], rows.value[k]);
    for (PetscInt k = rows.off_start[i]; k < rows.off_start[i + 1]; ++k)
      f(colmap[rows.off_column[k]], rows.off_value[k]);
  }
};

RowView row_view(Mat M, const LocalRows& rows) {
  Mat Ad, Ao;
  const PetscInt* colmap = nullptr;
  CMG_PETSC_CALL(MatMPIAIJGetSeqAIJ(M, &Ad, &Ao, &colmap));
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(MatGetOwnershipRangeColumn(M, &first, &end));
  return RowView{rows, first, colmap};
}

long global_sum(long v, MPI_Comm comm) {
  long out = 0;
  if (MPI_Allreduce(&v, &out, 1, MPI_LONG, MPI_SUM, comm) != MPI_SUCCESS)
    throw std::runtime_error("DistributedGalerkinHierarchy: MPI_Allreduce failed");
  return out;
}

MPI_Comm comm_of(Mat M) {
  MPI_Comm c = MPI_COMM_NULL;
  CMG_PETSC_CALL(PetscObjectGetComm(reinterpret_cast<PetscObject>(M), &c));
  return c;
}

/// C = PᵀAP as a MatProduct (MatProductNumeric(C) recomputes it). PETSc's
/// "nonscalable" PtAP keeps a dense row of the coarse size per rank and is
/// 2–2.5 × faster than its default "scalable" one (1.16e6-dof Hertz, 1 rank:
/// symbolic 1.2 s against 3.1 s, numeric 0.96 s against 2.3 s for the same
/// products); it is used while that row stays small (≤ 4e6 coarse dofs, 64 MB).
Handle<Mat> galerkin_product(Mat A, Mat P) {
  PetscInt n_coarse = 0;
  CMG_PETSC_CALL(MatGetSize(P, nullptr, &n_coarse));
  Mat C = nullptr;
  CMG_PETSC_CALL(MatProductCreate(A, P, nullptr, &C));
  Handle<Mat> out(C);
  CMG_PETSC_CALL(MatProductSetType(C, MATPRODUCT_PtAP));
  CMG_PETSC_CALL(MatProductSetAlgorithm(C, n_coarse <= 4000000 ? "nonscalable" : "scalable"));
  CMG_PETSC_CALL(MatProductSetFill(C, PETSC_DEFAULT));
  CMG_PETSC_CALL(MatProductSetFromOptions(C));
  CMG_PETSC_CALL(MatProductSymbolic(C));
  CMG_PETSC_CALL(MatProductNumeric(C));
  return out;
}

}  // namespace

// Rows of the finest P_full at the ghost dofs of the fine matrix (its
// off-rank columns, in LocalRows' ghost order), their columns global.
struct DistributedGalerkinHierarchy::GhostRows {
  Mat sub = nullptr;
  const PetscInt *start = nullptr, *column = nullptr;
  const PetscScalar* value = nullptr;
  GhostRows(Mat P, Mat A) {
    Mat Ad, Ao;
    const PetscInt* colmap = nullptr;
    CMG_PETSC_CALL(MatMPIAIJGetSeqAIJ(A, &Ad, &Ao, &colmap));
    PetscInt n_ghosts = 0, n_coarse = 0;
    CMG_PETSC_CALL(MatGetSize(Ao, nullptr, &n_ghosts));
    CMG_PETSC_CALL(MatGetSize(P, nullptr, &n_coarse));
    Handle<IS> rows, columns;
    CMG_PETSC_CALL(ISCreateGeneral(PETSC_COMM_SELF, n_ghosts, colmap, PETSC_COPY_VALUES, rows.out()));
    CMG_PETSC_CALL(ISCreateStride(PETSC_COMM_SELF, n_coarse, 0, 1, columns.out()));  // all: global numbers
    IS r = rows.get(), c = columns.get();
    Mat* subs = nullptr;
    CMG_PETSC_CALL(MatCreateSubMatrices(P, 1, &r, &c, MAT_INITIAL_MATRIX, &subs));
    sub = subs[0];
    CMG_PETSC_CALL(PetscFree(subs));
    PetscInt n = 0;
    PetscBool done = PETSC_FALSE;
    CMG_PETSC_CALL(MatGetRowIJ(sub, 0, PETSC_FALSE, PETSC_FALSE, &n, &start, &column, &done));
    if (!done) throw std::runtime_error("DistributedGalerkinHierarchy: the ghost rows of P give no CSR");
    CMG_PETSC_CALL(MatSeqAIJGetArrayRead(sub, &value));
  }
  ~GhostRows() {
    PetscInt n = 0;
    PetscBool done = PETSC_FALSE;
    MatSeqAIJRestoreArrayRead(sub, &value);
    MatRestoreRowIJ(sub, 0, PETSC_FALSE, PETSC_FALSE, &n, &start, &column, &done);
    MatDestroy(&sub);
  }
  GhostRows(const GhostRows&) = delete;
  GhostRows& operator=(const GhostRows&) = delete;
};

DistributedGalerkinHierarchy::DistributedGalerkinHierarchy(const DistributedGridHierarchy& h,
                                                           const DistributedLinearSystem& system, int level)
    : system_(system) {
  if (level < 0) level = h.n_levels() - 1;
  if (level >= h.n_levels()) throw std::out_of_range("DistributedGalerkinHierarchy: no such level");
  const int n = level + 1;
  P_full_.resize(n);
  P_.resize(n);
  coarse_.resize(n);
  dead_.resize(n);
  p_rows_.resize(n);
  for (int l = 1; l < n; ++l) {
    P_full_[l] = solver_prolongation(h, system, n - 1, l);
    CMG_PETSC_CALL(MatDuplicate(P_full_[l], MAT_COPY_VALUES, P_[l].out()));
    CMG_PETSC_CALL(MatSetOption(P_[l], MAT_KEEP_NONZERO_PATTERN, PETSC_TRUE));
    p_rows_[l] = std::make_unique<LocalRows>(P_full_[l]);
  }
  update(system.fixed);
}

DistributedGalerkinHierarchy::~DistributedGalerkinHierarchy() = default;

void DistributedGalerkinHierarchy::update(const std::vector<char>& drop, bool fine_values_changed) {
  const int L = n_levels() - 1;
  if (L == 0) return;
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(P_[L], &first, &end));
  if (static_cast<PetscInt>(drop.size()) != end - first)
    throw std::invalid_argument("DistributedGalerkinHierarchy::update: not one flag per owned dof");
  const bool first_time = coarse_[L - 1].get() == nullptr;
  const std::vector<char> old_drop = first_time ? drop : drop_;
  bool incremental = false;
  if (!first_time && !fine_values_changed) {
    long changed = 0;
    for (std::size_t i = 0; i < drop.size(); ++i) changed += drop[i] != old_drop[i];
    const long total = global_sum(changed, comm_of(P_[L]));
    if (total == 0) return;  // nothing to do
    PetscInt n_fine = 0;
    CMG_PETSC_CALL(MatGetSize(P_[L], &n_fine, nullptr));
    // Each changed row costs about its stencil × |p_k| × |p_m| insertions;
    // beyond a twentieth of the rows the product is cheaper.
    incremental = 20 * total <= n_fine;
  }
  drop_ = drop;
  std::vector<char> rows = drop;
  for (int l = L; l >= 1; --l) {
    const std::vector<char> old_dead = coarse_[l - 1].get() ? dead_[l - 1] : std::vector<char>{};
    if (l == L && incremental) {
      set_rows(old_drop, drop);
      add_changed_rows(old_drop, drop);
      ++incremental_updates_;
    } else {
      CMG_PETSC_CALL(MatCopy(P_full_[l], P_[l], SAME_NONZERO_PATTERN));
      PetscInt lo = 0, hi = 0;
      CMG_PETSC_CALL(MatGetOwnershipRange(P_[l], &lo, &hi));
      std::vector<PetscInt> zero;
      for (PetscInt i = 0; i < hi - lo; ++i)
        if (rows[i]) zero.push_back(lo + i);
      CMG_PETSC_CALL(MatZeroRows(P_[l], static_cast<PetscInt>(zero.size()), zero.data(), 0.0, nullptr, nullptr));
      if (coarse_[l - 1].get() == nullptr) {
        coarse_[l - 1] = galerkin_product(matrix(l), P_[l]);
        // Updates add into the pattern PtAP made (dropped rows included).
        CMG_PETSC_CALL(MatSetOption(coarse_[l - 1], MAT_NEW_NONZERO_LOCATION_ERR, PETSC_TRUE));
      } else {
        CMG_PETSC_CALL(MatProductNumeric(coarse_[l - 1]));
      }
    }
    dead_[l - 1] = dead_dofs(l, rows);
    decouple(l - 1, old_dead, dead_[l - 1]);
    rows = dead_[l - 1];
  }
}

// Rows of the finest P̂ that changed: p_k or 0.
void DistributedGalerkinHierarchy::set_rows(const std::vector<char>& old_drop, const std::vector<char>& new_drop) {
  const int L = n_levels() - 1;
  const LocalRows& pr = *p_rows_[L];
  const RowView view = row_view(P_full_[L], pr);
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(P_[L], &first, &end));
  std::vector<PetscInt> cols;
  std::vector<PetscScalar> vals;
  for (int k = 0; k < pr.n_rows(); ++k) {
    if (old_drop[k] == new_drop[k]) continue;
    cols.clear();
    vals.clear();
    view.for_each(k, [&](PetscInt c, double v) {
      cols.push_back(c);
      vals.push_back(new_drop[k] ? 0.0 : v);
    });
    const PetscInt row = first + k;
    CMG_PETSC_CALL(
        MatSetValues(P_[L], 1, &row, static_cast<PetscInt>(cols.size()), cols.data(), vals.data(), INSERT_VALUES));
  }
  CMG_PETSC_CALL(MatAssemblyBegin(P_[L], MAT_FINAL_ASSEMBLY));
  CMG_PETSC_CALL(MatAssemblyEnd(P_[L], MAT_FINAL_ASSEMBLY));
}

void DistributedGalerkinHierarchy::add_changed_rows(const std::vector<char>& old_drop,
                                                    const std::vector<char>& new_drop) {
  const int L = n_levels() - 1;
  Mat A = matrix(L), C = coarse_[L - 1].get();
  if (!fine_rows_) fine_rows_ = std::make_unique<LocalRows>(A);
  if (!ghost_rows_) ghost_rows_ = std::make_unique<GhostRows>(P_full_[L], A);
  const LocalRows& ar = *fine_rows_;
  const LocalRows& pr = *p_rows_[L];
  const RowView p_own = row_view(P_full_[L], pr);
  const GhostRows& pg = *ghost_rows_;

  // The old dead dofs' unit diagonals out first: the update adds to the
  // coarse matrix as P̂ᵀAP̂ has it (zero there).
  PetscInt cfirst = 0, cend = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(C, &cfirst, &cend));
  for (PetscInt i = 0; i < cend - cfirst; ++i)
    if (dead_[L - 1][i]) CMG_PETSC_CALL(MatSetValue(C, cfirst + i, cfirst + i, 0.0, INSERT_VALUES));
  CMG_PETSC_CALL(MatAssemblyBegin(C, MAT_FLUSH_ASSEMBLY));
  CMG_PETSC_CALL(MatAssemblyEnd(C, MAT_FLUSH_ASSEMBLY));

  // The ghosts' flags: 2·old + new.
  Handle<Vec> code;
  CMG_PETSC_CALL(MatCreateVecs(A, nullptr, code.out()));
  PetscScalar* c = nullptr;
  CMG_PETSC_CALL(VecGetArray(code, &c));
  for (std::size_t i = 0; i < new_drop.size(); ++i) c[i] = 2.0 * old_drop[i] + new_drop[i];
  CMG_PETSC_CALL(VecRestoreArray(code, &c));
  const double* ghost_code = fine_rows_->ghosts(code);

  // Per changed row k the pairs (k, m) share the factor p_k, so they are
  // summed first: C += p_k ⊗ v_k + w_k ⊗ p_k with v_k = Σ_m s_km a_km p_m and
  // w_k = Σ_{m unchanged} c_k a_km p_m. One outer product per changed row
  // instead of one per pair cuts the insertions by about the stencil size —
  // what matters when the rows of P̂ are wide (mortar slave rows (I + F⁻)P)
  // and many of them land in other ranks' rows of C through the stash.
  struct Row {  // a sparse coarse vector: global columns and values
    std::vector<PetscInt> col;
    std::vector<PetscScalar> val;
  };
  auto own_row = [&](int k, Row& r) {
    r.col.clear();
    r.val.clear();
    p_own.for_each(k, [&](PetscInt j, double v) {
      r.col.push_back(j);
      r.val.push_back(v);
    });
  };
  using Terms = std::vector<std::pair<PetscInt, PetscScalar>>;
  auto accumulate_own = [&](Terms& t, double s, int m) {
    p_own.for_each(m, [&](PetscInt j, double v) { t.emplace_back(j, s * v); });
  };
  auto accumulate_ghost = [&](Terms& t, double s, int g) {
    for (PetscInt e = pg.start[g]; e < pg.start[g + 1]; ++e) t.emplace_back(pg.column[e], s * pg.value[e]);
  };
  auto merge = [](Terms& t, Row& r) {  // sorted, equal columns summed
    std::sort(t.begin(), t.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    r.col.clear();
    r.val.clear();
    for (const auto& [j, v] : t) {
      if (!r.col.empty() && r.col.back() == j)
        r.val.back() += v;
      else
        r.col.push_back(j), r.val.push_back(v);
    }
    t.clear();
  };
  std::vector<PetscScalar> block;
  auto add = [&](const Row& a, const Row& b) {  // C += a ⊗ b
    if (a.col.empty() || b.col.empty()) return;
    block.resize(a.col.size() * b.col.size());
    for (std::size_t p = 0; p < a.col.size(); ++p)
      for (std::size_t q = 0; q < b.col.size(); ++q) block[p * b.col.size() + q] = a.val[p] * b.val[q];
    CMG_PETSC_CALL(MatSetValues(C, static_cast<PetscInt>(a.col.size()), a.col.data(),
                                static_cast<PetscInt>(b.col.size()), b.col.data(), block.data(), ADD_VALUES));
  };

  Row pk, v, w;
  Terms tv, tw;
  for (int k = 0; k < ar.n_rows(); ++k) {
    if (old_drop[k] == new_drop[k]) continue;
    const int alive_old_k = !old_drop[k], alive_new_k = !new_drop[k];
    // s: the factor of the pair (k, m); c: of (m, k) for an unchanged live m.
    auto factors = [&](bool m_old, bool m_new) {
      const int s = alive_new_k * !m_new - alive_old_k * !m_old;
      const int c = m_old == m_new && !m_new ? alive_new_k - alive_old_k : 0;
      return std::pair{s, c};
    };
    for (PetscInt e = ar.start[k]; e < ar.start[k + 1]; ++e) {
      const int m = static_cast<int>(ar.column[e]);
      if (ar.value[e] == 0.0) continue;
      const auto [s, c] = factors(old_drop[m], new_drop[m]);
      if (s != 0) accumulate_own(tv, s * ar.value[e], m);
      if (c != 0) accumulate_own(tw, c * ar.value[e], m);
    }
    for (PetscInt e = ar.off_start[k]; e < ar.off_start[k + 1]; ++e) {
      const int g = static_cast<int>(ar.off_column[e]);
      if (ar.off_value[e] == 0.0) continue;
      const int cg = static_cast<int>(ghost_code[g]);
      const auto [s, c] = factors(cg >= 2, cg % 2 == 1);
      if (s != 0) accumulate_ghost(tv, s * ar.off_value[e], g);
      if (c != 0) accumulate_ghost(tw, c * ar.off_value[e], g);
    }
    own_row(k, pk);
    merge(tv, v);
    merge(tw, w);
    add(pk, v);
    add(w, pk);
  }
  CMG_PETSC_CALL(MatAssemblyBegin(C, MAT_FINAL_ASSEMBLY));
  CMG_PETSC_CALL(MatAssemblyEnd(C, MAT_FINAL_ASSEMBLY));
}

// Coarse dofs of level l − 1 without a live fine row: no nonzero of P_full_l
// in their column on a row not dropped. Counted over the ranks.
std::vector<char> DistributedGalerkinHierarchy::dead_dofs(int l, const std::vector<char>& drop) const {
  const LocalRows& pr = *p_rows_[l];
  const RowView view = row_view(P_full_[l], pr);
  Handle<Vec> count;
  CMG_PETSC_CALL(MatCreateVecs(P_full_[l], count.out(), nullptr));
  CMG_PETSC_CALL(VecSet(count, 0.0));
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(VecGetOwnershipRange(count, &first, &end));
  PetscScalar* a = nullptr;
  CMG_PETSC_CALL(VecGetArray(count, &a));
  std::vector<PetscInt> off;
  for (int k = 0; k < pr.n_rows(); ++k) {
    if (drop[k]) continue;
    for (PetscInt e = pr.start[k]; e < pr.start[k + 1]; ++e)
      if (pr.value[e] != 0.0) a[pr.column[e]] += 1.0;
    for (PetscInt e = pr.off_start[k]; e < pr.off_start[k + 1]; ++e)
      if (pr.off_value[e] != 0.0) off.push_back(view.colmap[pr.off_column[e]]);
  }
  CMG_PETSC_CALL(VecRestoreArray(count, &a));
  const std::vector<PetscScalar> ones(off.size(), 1.0);
  CMG_PETSC_CALL(VecSetValues(count, static_cast<PetscInt>(off.size()), off.data(), ones.data(), ADD_VALUES));
  CMG_PETSC_CALL(VecAssemblyBegin(count));
  CMG_PETSC_CALL(VecAssemblyEnd(count));
  const PetscScalar* r = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(count, &r));
  std::vector<char> dead(end - first, 0);
  for (PetscInt i = 0; i < end - first; ++i) dead[i] = r[i] == 0.0;
  CMG_PETSC_CALL(VecRestoreArrayRead(count, &r));
  return dead;
}

// Dead dofs of level l: their rows and columns zero (exactly: P̂ᵀAP̂ has
// zeros there, an update round-off), a unit diagonal.
void DistributedGalerkinHierarchy::decouple(int l, const std::vector<char>& old_dead, const std::vector<char>& dead) {
  Mat C = coarse_[l].get();
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(C, &first, &end));
  const bool any = std::find(dead.begin(), dead.end(), 1) != dead.end();
  const bool any_old = std::find(old_dead.begin(), old_dead.end(), 1) != old_dead.end();
  if (global_sum(any || any_old, comm_of(C)) == 0) return;
  std::vector<std::vector<PetscInt>> columns;
  for (PetscInt i = 0; i < end - first; ++i) {
    if (!dead[i]) continue;
    PetscInt n = 0;
    const PetscInt* cols = nullptr;
    CMG_PETSC_CALL(MatGetRow(C, first + i, &n, &cols, nullptr));
    columns.emplace_back(cols, cols + n);
    CMG_PETSC_CALL(MatRestoreRow(C, first + i, &n, &cols, nullptr));
  }
  // A dead dof without a diagonal in the pattern (a structurally empty
  // column of P) gets one; the products after that keep it.
  CMG_PETSC_CALL(MatSetOption(C, MAT_NEW_NONZERO_LOCATION_ERR, PETSC_FALSE));
  CMG_PETSC_CALL(MatSetOption(C, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_FALSE));
  std::size_t next = 0;
  for (PetscInt i = 0; i < end - first; ++i) {
    if (!dead[i]) continue;
    const PetscInt row = first + i;
    const PetscScalar zero = 0.0, one = 1.0;
    for (const PetscInt j : columns[next++])
      if (j != row) {
        CMG_PETSC_CALL(MatSetValues(C, 1, &row, 1, &j, &zero, INSERT_VALUES));
        CMG_PETSC_CALL(MatSetValues(C, 1, &j, 1, &row, &zero, INSERT_VALUES));
      }
    CMG_PETSC_CALL(MatSetValues(C, 1, &row, 1, &row, &one, INSERT_VALUES));
  }
  CMG_PETSC_CALL(MatAssemblyBegin(C, MAT_FINAL_ASSEMBLY));
  CMG_PETSC_CALL(MatAssemblyEnd(C, MAT_FINAL_ASSEMBLY));
  CMG_PETSC_CALL(MatSetOption(C, MAT_NEW_NONZERO_LOCATION_ERR, PETSC_TRUE));
}

Mat DistributedGalerkinHierarchy::matrix(int l) const {
  return l == n_levels() - 1 ? system_.A.get() : coarse_.at(l).get();
}

}  // namespace cmg::parallel
