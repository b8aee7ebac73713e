#include "solver/linear_correction.hh"

#include <stdexcept>

#include "solver/cg.hh"

namespace cmg::solver {

MultigridCycleCorrection::MultigridCycleCorrection(int cycles) : cycles_(cycles) {
  if (cycles < 1) throw std::invalid_argument("MultigridCycleCorrection: cycles < 1");
}

void MultigridCycleCorrection::compute(const TruncatedLinearSystem& system, const Vector& r, Vector& c) {
  for (int k = 0; k < cycles_; ++k) system.multigrid.cycle(r, c);
}

PcgCorrection::PcgCorrection(int iterations) : iterations_(iterations) {
  if (iterations < 1) throw std::invalid_argument("PcgCorrection: iterations < 1");
}

void PcgCorrection::compute(const TruncatedLinearSystem& system, const Vector& r, Vector& c) {
  CgOptions cg;
  cg.max_iterations = iterations_;
  cg.tolerance = 0.0;  // a fixed number of steps: the line search does the rest
  pcg(system.matrix, r, c, &system.multigrid, cg);
}

}  // namespace cmg::solver
