// What the monotone solvers of a parallel run (DistributedTnnmg,
// DistributedMonotoneMultigrid) share around their iteration: the stop
// criterion — the energy norm of the correction, relative to the first
// correction (the serial loop's default) or to the iterate (contactmg run's,
// contact::ContactSolveOptions) — and the history with its count of energy
// rises, which must stay zero on every partition. Nested iteration may stop
// at discretization accuracy instead (the serial loop's
// solver::LoopOptions::discretization_stop, the same rule).
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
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
  /// Instead of `tolerance` (with a start prolongated from the coarser
  /// level): stop once the algebraic error estimate ρ/(1−ρ)·‖x_k − x_{k−1}‖_A
  /// is at most discretization_fraction · ‖x_k − x_0‖_A, ρ the larger of the
  /// last two measured rates and discretization_rate_floor; not before
  /// iteration 2, nor while ρ ≥ 1 (solver/loop_solver.hh says why).
  bool discretization_stop = false;
  double discretization_fraction = 0.1;
  double discretization_rate_floor = 0.1;
};

struct MonotoneHistory {
  int iterations = 0;
  bool converged = false;
  long energy_increases = 0;
  std::vector<double> energies;     ///< J(x_k), k = 0..iterations (the caller stores J(x_0))
  std::vector<double> corrections;  ///< ‖x_k − x_{k−1}‖_A, k = 1..iterations
  std::string reason;               ///< why it stopped (empty: it did not)

  /// Records iteration k with J(x_k), ‖x_k − x_{k−1}‖_A, ‖x_k‖_A (only read
  /// when relative_to_iterate) and ‖x_k − x_0‖_A (only read with the
  /// discretization stop); true when the criterion stops it (converged and
  /// reason are then set).
  bool record(int k, double energy, double correction, double iterate_norm, double distance_to_start,
              const MonotoneStopCriterion& c) {
    if (energy > energies.back() + c.energy_increase_tolerance * (1.0 + (energy < 0 ? -energy : energy)))
      ++energy_increases;
    energies.push_back(energy);
    corrections.push_back(correction);
    iterations = k;
    if (k == 1) first_correction_ = correction;
    char text[200];
    if (c.discretization_stop) {
      converged = correction == 0.0;
      if (!converged && k >= 2) {
        auto rate = [&](int j) { return corrections[j - 1] / corrections[j - 2]; };  // ‖c_j‖ / ‖c_{j−1}‖
        const double rho = std::max({rate(k), k >= 3 ? rate(k - 1) : 0.0, c.discretization_rate_floor});
        const double algebraic = rho / (1.0 - rho) * correction;
        converged = rho < 1.0 && algebraic <= c.discretization_fraction * distance_to_start;
        std::snprintf(text, sizeof text,
                      "algebraic error estimate %.3e (rate %.3e) <= %.3e of the discretization error estimate %.3e",
                      algebraic, rho, c.discretization_fraction, distance_to_start);
      } else {
        std::snprintf(text, sizeof text, "correction is exactly zero at iteration %d", k);
      }
    } else {
      const double reference = c.relative_to_iterate ? iterate_norm : first_correction_;
      converged = correction <= c.tolerance * reference;
      std::snprintf(text, sizeof text, "relative correction %.3e <= tolerance %.3e",
                    reference > 0 ? correction / reference : 0.0, c.tolerance);
    }
    if (converged) reason = text;
    return converged;
  }

 private:
  double first_correction_ = 0.0;
};

}  // namespace cmg::parallel
