// A linear system in the coordinates the solvers see (DESIGN.md, "The
// discrete problem"): x = T x̃ with T the composition of the mortar basis
// changes of all pairs and the rotations of every constrained node's frame,
// so that the solver gets Ã = TᵀAT, b̃ = Tᵀb, box bounds on x̃ and the
// prolongations in the same coordinates (the finest one T⁻¹P, glued pairs on
// every level).
//
// The system carries its frame: to_solver()/to_global() are the only ways
// between the coordinates, and energy() is J evaluated in the frame the
// vector is in, so post-processing cannot mix a rotated matrix with a
// displacement in global coordinates (J is invariant under the change:
// ½x̃ᵀÃx̃ − b̃ᵀx̃ = ½xᵀAx − bᵀx).
//
// Built by ContactProblem; not copyable or movable, because the
// BoxConstrainedProblem it hands out lends its matrix.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "contact/assembly.hh"
#include "contact/signorini.hh"
#include "solver/box_problem.hh"
#include "transfer/basis_change.hh"

namespace cmg::contact {

class TransformedSystem {
 public:
  TransformedSystem(const TransformedSystem&) = delete;
  TransformedSystem& operator=(const TransformedSystem&) = delete;

  int block_size() const { return sys_.block_size; }
  long n_dofs() const { return static_cast<long>(sys_.A.rows()); }
  /// Ã, b̃ and the bounds (solver coordinates).
  const solver::Matrix& matrix() const { return sys_.A; }
  const solver::Vector& rhs() const { return problem_->rhs(); }
  const solver::Vector& lower() const { return problem_->lower(); }
  const solver::Vector& upper() const { return problem_->upper(); }
  /// Dirichlet dofs and their values: the same in both coordinates (no
  /// frame rotates or changes a fixed dof).
  const solver::DofMask& fixed() const { return sys_.fixed; }
  const solver::Vector& fixed_values() const { return sys_.dirichlet_values; }
  /// P_1..P_L (dofs, blocks expanded) in solver coordinates.
  const std::vector<solver::Matrix>& prolongations() const { return prolongations_; }
  /// min ½x̃ᵀÃx̃ − b̃ᵀx̃ over lower ≤ x̃ ≤ upper (lends this system's matrix).
  const solver::BoxConstrainedProblem& problem() const { return *problem_; }

  /// x̃ = T⁻¹ u and u = T x̃.
  solver::Vector to_solver(const solver::Vector& u_global) const;
  solver::Vector to_global(const solver::Vector& x_solver) const;
  /// The physical energy ½uᵀKu − fᵀu of the solution x̃ (solver coordinates)
  /// or u (global coordinates), Dirichlet lifting included.
  double energy(const solver::Vector& x_solver) const;
  double energy_of_global(const solver::Vector& u_global) const { return energy(to_solver(u_global)); }

  /// The constraint sets: the rigid obstacle (if any) and one per mortar
  /// pair, glued ones included, in the order their basis changes are
  /// composed; pair_index(k) is the ContactProblem pair of set k.
  const SignoriniContact* obstacle_constraint() const { return obstacle_ ? &*obstacle_ : nullptr; }
  const std::vector<SignoriniContact>& pair_constraints() const { return pair_constraints_; }
  int pair_index(std::size_t k) const { return pair_order_[k]; }

 private:
  friend class ContactProblem;
  TransformedSystem() = default;
  void finish();  // bounds checks, the BoxConstrainedProblem

  // Transformed in place; finish() moves b̃ and the bounds into problem_
  // (one copy of each: three vectors of the problem's size saved).
  LinearSystem sys_;
  solver::Vector lo_, hi_;
  std::vector<solver::Matrix> prolongations_;
  // u = T_1 T_2 ⋯ R x̃: the pairs' changes and rotations in pair_order_,
  // then the obstacle's rotation.
  std::vector<transfer::MortarBasisChange> changes_;
  std::vector<SignoriniContact> pair_constraints_;
  std::vector<int> pair_order_;
  std::optional<SignoriniContact> obstacle_;
  std::unique_ptr<solver::BoxConstrainedProblem> problem_;
};

}  // namespace cmg::contact
