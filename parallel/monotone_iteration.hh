// What the monotone solvers of a parallel run (DistributedTnnmg,
// DistributedMonotoneMultigrid) share around their iteration: the stop
// criterion — the energy norm of the correction, relative to the first
// correction (the serial loop's default) or to the iterate (contactmg run's,
// contact::ContactSolveOptions) — and the history with its count of energy
// rises, which must stay zero on every partition.
#pragma once

#include <vector>

namespace cmg::parallel {

struct MonotoneStopCriterion {
  int max_iterations = 100;
  /// Stop on ‖x_k − x_{k−1}‖_A ≤ tolerance · ‖x_1 − x_0‖_A.
  double tolerance = 1e-8;
  /// Stop on ‖x_k − x_{k−1}‖_A ≤ tolerance · ‖x_k‖_A instead.
  bool relative_to_iterate = false;
  /// An energy rise larger than this (relative to |J| + 1) counts as a
  /// monotonicity violation.
  double energy_increase_tolerance = 1e-12;
};

struct MonotoneHistory {
  int iterations = 0;
  bool converged = false;
  long energy_increases = 0;
  std::vector<double> energies;     ///< J(x_k), k = 0..iterations (the caller stores J(x_0))
  std::vector<double> corrections;  ///< ‖x_k − x_{k−1}‖_A, k = 1..iterations

  /// Records iteration k with J(x_k), ‖x_k − x_{k−1}‖_A and ‖x_k‖_A (only
  /// read when relative_to_iterate); true when the criterion stops it
  /// (converged is then set).
  bool record(int k, double energy, double correction, double iterate_norm, const MonotoneStopCriterion& c) {
    if (energy > energies.back() + c.energy_increase_tolerance * (1.0 + (energy < 0 ? -energy : energy)))
      ++energy_increases;
    energies.push_back(energy);
    corrections.push_back(correction);
    iterations = k;
    if (k == 1) first_correction_ = correction;
    converged = correction <= c.tolerance * (c.relative_to_iterate ? iterate_norm : first_correction_);
    return converged;
  }

 private:
  double first_correction_ = 0.0;
};

}  // namespace cmg::parallel
