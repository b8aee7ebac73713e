#include "solver/cg.hh"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace cmg::solver {

SolveResult pcg(const LinearOperator& A, const Vector& b, Vector& x, Preconditioner* M, const CgOptions& options) {
  const int n = A.rows();
  if (b.size() != n || x.size() != n)
    throw std::invalid_argument("pcg: operator has " + std::to_string(n) + " rows, b " + std::to_string(b.size()) +
                                ", x " + std::to_string(x.size()));
  SolveResult result;
  Vector r(n), z(n), p(n), q(n);
  if (x.isZero(0.0)) {
    r = b;  // the usual start of inner solves: saves a matvec
  } else {
    A.apply(x, q);
    r = b - q;
  }
  const double r0 = r.norm();
  result.initial_norm = r0;
  result.final_norm = r0;
  auto record = [&](int k, double rel) {
    IterationRecord rec;
    rec.iteration = k;
    rec.norm = rel;
    rec.rate = result.history.empty() || result.history.back().norm == 0.0 ? 0.0 : rel / result.history.back().norm;
    result.history.push_back(rec);
    if (options.on_iteration) options.on_iteration(rec);
  };
  record(0, 1.0);
  if (!std::isfinite(r0)) {
    result.reason = "initial residual is not finite";
    return result;
  }
  if (r0 == 0.0) {
    result.converged = true;
    result.reason = "initial residual is zero";
    return result;
  }
  auto precondition = [&]() {
    if (M)
      M->apply(r, z);
    else
      z = r;
  };
  precondition();
  double rz = r.dot(z);
  if (!(rz > 0.0)) {
    result.reason = "preconditioner breakdown at iteration 0 (rᵀz = " + std::to_string(rz) +
                    "): preconditioner not positive definite";
    return result;
  }
  p = z;
  for (int k = 1; k <= options.max_iterations; ++k) {
    A.apply(p, q);
    const double pq = p.dot(q);
    if (!std::isfinite(pq)) {
      result.reason = "NaN or infinity in pᵀAp at iteration " + std::to_string(k);
      break;
    }
    if (pq <= 0.0) {
      result.reason = "breakdown at iteration " + std::to_string(k) + ": pᵀAp = " + std::to_string(pq) +
                      " <= 0, operator not positive definite";
      break;
    }
    const double alpha = rz / pq;
    x += alpha * p;
    r -= alpha * q;
    const double rn = r.norm();
    result.iterations = k;
    result.final_norm = rn;
    record(k, rn / r0);
    if (!std::isfinite(rn)) {
      result.reason = "residual is NaN or infinite at iteration " + std::to_string(k);
      break;
    }
    if (rn <= options.tolerance * r0) {
      result.converged = true;
      result.reason = "relative residual " + scientific(rn / r0) + " <= tolerance " + scientific(options.tolerance);
      break;
    }
    precondition();
    const double rz_new = r.dot(z);
    if (!(rz_new > 0.0)) {
      result.reason = "preconditioner breakdown at iteration " + std::to_string(k) +
                      " (rᵀz = " + std::to_string(rz_new) + "): preconditioner not positive definite";
      break;
    }
    p = z + (rz_new / rz) * p;
    rz = rz_new;
  }
  if (result.reason.empty())
    result.reason = "maximum number of iterations (" + std::to_string(options.max_iterations) + ") reached";
  result.rate = asymptotic_rate(result.history);
  return result;
}

}  // namespace cmg::solver
