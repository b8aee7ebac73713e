// Fast Galerkin triple products Pᵀ A P for multigrid coarse matrices.
//
// Multigrid needs the coarse matrices A_{l-1} = P_lᵀ A_l P_l once in a linear
// solve, but truncated multigrid (TNNMG, Gräser & Kornhuber 2009; Kornhuber
// 1994) needs them again in every iteration, because the truncated
// prolongation changes with the active set. The active set lives on the
// contact surface, so only a few coarse rows change: GalerkinProduct keeps the
// symbolic pattern and recomputes values only, for all rows (`update`) or for
// given rows (`update_rows`).
//
// Algorithm: row-by-row (Gustavson). For a coarse row I the fine row vector
// w = Σ_k (Pᵀ)_Ik A_k,: is accumulated first (dense accumulator + marker over
// the fine dofs), then C_I,: = Σ_j w_j P_j,: (dense accumulator over the coarse
// dofs). Pᵀ is built once as a CSR matrix. This reads each row of A about as
// often as a fine dof has coarse parents (1-2 times) and needs no
// intermediate product matrix.
#pragma once

#include <span>
#include <vector>

#include "solver/types.hh"

namespace cmg::solver {

/// Pᵀ A P for square A (P.rows() == A.rows()). The pattern always contains the
/// diagonal. Same as GalerkinProduct(P, A).result(), without keeping state.
Matrix galerkin_product(const Matrix& P, const Matrix& A);

/// Symmetric changes Σ_t s_t (u_t v_tᵀ + v_t u_tᵀ + a_t u_t u_tᵀ) of a matrix,
/// u_t and v_t sparse: the form in which a truncation change of the fine
/// level reaches every coarse matrix (GalerkinProduct::update_mask_changes,
/// apply_changes): restricted by P̂ᵀ a change keeps its form, so it passes
/// down the levels without recomputing their rows.
struct RankTwoChanges {
  std::vector<double> s, a;
  std::vector<int> start{0};  ///< u_t = entries [start[2t], start[2t+1]), v_t = [start[2t+1], start[2t+2])
  std::vector<int> index;
  std::vector<double> value;
  int size() const { return static_cast<int>(s.size()); }
  void clear() {
    s.clear();
    a.clear();
    start.assign(1, 0);
    index.clear();
    value.clear();
  }
};

/// Pᵀ A P with a reusable symbolic pattern.
///
/// Owns a copy of P and of Pᵀ. The pattern is computed from the structural
/// nonzeros of P and A at construction and contains the diagonal; later calls
/// must pass an A whose pattern is contained in the original one (checked
/// cheaply by size and nonzero count only).
///
/// Optional row truncation: set_row_mask(mask) makes the rows of P at masked
/// fine dofs count as zero in the following updates, without changing the
/// pattern (so that the truncation can change from one TNNMG iteration to the
/// next). The mask is lent and must stay alive while it is set.
///
/// Not thread-safe (uses internal work arrays).
class GalerkinProduct {
 public:
  GalerkinProduct() = default;
  /// Symbolic and numeric product. A is lent for the call only; the row
  /// mask (see set_row_mask) applies from the first numeric product on.
  /// The rvalue overload takes P over without a copy (Eigen 3.4's sparse
  /// matrices have no move operations: std::move alone would copy).
  GalerkinProduct(Matrix&& P, const Matrix& A, const DofMask* row_mask = nullptr);
  GalerkinProduct(const Matrix& P, const Matrix& A, const DofMask* row_mask = nullptr);
  // Moves swap the matrices (a defaulted move would copy them, see above).
  GalerkinProduct(GalerkinProduct&& other) noexcept { swap(other); }
  GalerkinProduct& operator=(GalerkinProduct&& other) noexcept {
    swap(other);
    return *this;
  }
  GalerkinProduct(const GalerkinProduct&) = default;
  GalerkinProduct& operator=(const GalerkinProduct&) = default;
  void swap(GalerkinProduct& other) noexcept;

  /// Recomputes all values (pattern kept).
  void update(const Matrix& A);
  /// Recomputes the values of the given coarse rows only (any order,
  /// duplicates allowed). The caller decides which rows changed: for a change
  /// of A in rows/columns F, the rows {I : P_jI ≠ 0, j ∈ F}; for a change of
  /// the truncation at fine dofs F, those of the A-neighbours of F as well.
  void update_rows(const Matrix& A, std::span<const int> coarse_rows);

  /// The row mask changed at the fine dofs `changed` (each listed once; the
  /// lent mask already holds the new state). Updates the values by the exact
  /// change of one dof m at a time: with p = P_m,: and y = Σ A_mk P̂_k,:
  /// over the unmasked k ≠ m, masking m subtracts p yᵀ + y pᵀ + A_mm p pᵀ and
  /// unmasking it adds the same. That costs |P_m,:| rows of C per changed dof
  /// instead of recomputing every coarse row near it (update_rows), which
  /// for a wide prolongation (smoothed aggregation) is most of the work of a
  /// TNNMG truncation change. A must be symmetric and the one the values
  /// were computed with (or, for dofs whose mask is cleared, A as it is
  /// now). Appends the coarse rows whose values changed to `rows` (no
  /// duplicates within the call) and, if given, the changes applied to
  /// `applied`. False, with nothing changed, if the pattern of C is not
  /// symmetric.
  bool update_mask_changes(const Matrix& A, std::span<const int> changed, std::vector<int>& rows,
                           RankTwoChanges* applied = nullptr);
  /// A changed by `changes` (fine coordinates) since the values were
  /// computed: adds P̂ᵀ ΔA P̂, with P̂ the rows of P unmasked as they were
  /// before the dofs `mask_changed` flipped (the mask holds the new state;
  /// apply those flips afterwards with update_mask_changes). Rows and
  /// `applied` as there; false if the pattern of C is not symmetric.
  bool apply_changes(const RankTwoChanges& changes, std::span<const int> mask_changed, std::vector<int>& rows,
                     RankTwoChanges* applied = nullptr);
  /// Entries a first update_mask_changes / apply_changes visits to set up
  /// (the transpose positions of C, the work arrays); 0 once set up.
  double change_setup_entries() const;
  /// Sets row and column I of C to zero (a coarse function that the mask
  /// made zero; exact, where update_mask_changes() leaves round-off).
  void zero_row_and_column(int I);
  /// Fine dofs whose P rows count as zero from now on (nullptr: none).
  /// Takes effect at the next update; does not recompute anything.
  void set_row_mask(const DofMask* mask);
  const DofMask* row_mask() const { return mask_; }

  /// The coarse matrix. Its values may be modified by the owner (e.g. a unit
  /// diagonal for dead coarse dofs) until the next update of those rows.
  const Matrix& result() const { return C_; }
  Matrix& result() { return C_; }
  const Matrix& prolongation() const { return P_; }
  const Matrix& restriction() const { return R_; }  ///< Pᵀ as CSR

 private:
  void symbolic_and_numeric(const Matrix& A);  // the pattern, and the values with the mask
  void numeric_row(int I, const Matrix& A);
  void check(const Matrix& A) const;
  unsigned next_stamp();
  bool build_transpose_positions();
  bool prepare_changes();
  void add_rank_two(double s, double a, const std::vector<int>& u_support, const std::vector<int>& v_support,
                    std::vector<int>& rows, RankTwoChanges* applied);

  Matrix P_, R_, C_;
  std::vector<int> transpose_;               // position of C_JI for each stored C_IJ (built on first use)
  std::vector<char> pending_;                // fine: mask flips not yet applied
  std::vector<double> p_;                    // coarse: u of the change at hand, zero between changes (v in acc_)
  std::vector<char> in_p_, in_rows_, in_y_;  // coarse markers, zero between calls
  long a_rows_ = 0, a_nnz_ = 0;              // of the A the pattern was built for
  const DofMask* mask_ = nullptr;
  std::vector<double> w_;       // fine accumulator
  std::vector<unsigned> mark_;  // fine marker (stamp per row)
  std::vector<int> touched_;    // fine dofs touched in the current row
  std::vector<double> acc_;     // coarse accumulator, zero between rows
  unsigned stamp_ = 0;
};

}  // namespace cmg::solver
