// The measured rate of a linear multigrid cycle, shared by the solver tests:
// the asymptotic energy-norm contraction of the error for A x = 0 from a
// pseudo-random start (fixed dofs zero).
#pragma once

#include <vector>

#include "solver/linear_multigrid.hh"
#include "solver/loop_solver.hh"
#include "test_solver_problems.hh"

namespace cmg::solver::testing {

inline double cycle_contraction_rate(LinearMultigrid& mg, const Matrix& A, const DofMask& fixed, int cycles,
                                     unsigned seed, double floor) {
  const EnergyNorm norm(A);
  const Vector b = Vector::Zero(A.rows());
  Vector x = random_vector(A.rows(), seed);
  zero_masked(x, fixed);
  std::vector<IterationRecord> history(1);
  history[0].norm = norm(x);
  for (int k = 1; k <= cycles; ++k) {
    mg.cycle(b, x);
    IterationRecord r;
    r.iteration = k;
    r.norm = norm(x);
    history.push_back(r);
  }
  return asymptotic_rate(history, 5, floor);
}

}  // namespace cmg::solver::testing
