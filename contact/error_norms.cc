#include "contact/error_norms.hh"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "contact/detail/dof_map.hh"
#include "contact/detail/fe_values.hh"
#include "contact/postprocess.hh"
#include "contact/stiffness.hh"

namespace cmg::contact {

namespace {

void check_size(const grid::Mesh& mesh, const solver::Vector& u, int block_size) {
  if (block_size < 1 || block_size > 3 || u.size() != static_cast<long>(mesh.n_nodes()) * block_size)
    throw std::invalid_argument("error norm: vector of " + std::to_string(u.size()) + " entries does not match " +
                                std::to_string(mesh.n_nodes()) + " nodes with block size " +
                                std::to_string(block_size));
}

// ∇(u − u_h) at point q, as H_ij (3×3, unused rows/columns zero).
Tensor error_gradient(const CellValues& cv, int q, const solver::Vector& u_h, const DofMap& dofs,
                      const ExactGradient& exact) {
  const int bs = dofs.block_size();
  const std::array<double, 9> g = exact(cv.point(q));
  Tensor H = Tensor::Zero();
  const int d = cv.dim();
  for (int i = 0; i < bs; ++i)
    for (int j = 0; j < d; ++j) {
      double s = g[3 * i + j];
      for (int a = 0; a < cv.n_nodes(); ++a) s -= u_h[dofs.dof(cv.node(a), i)] * cv.grad(q, a, j);
      H(i, j) = s;
    }
  return H;
}

}  // namespace

double l2_error(const grid::Mesh& mesh, const solver::Vector& u_h, int bs, const ExactValue& exact, int order) {
  check_size(mesh, u_h, bs);
  const DofMap dofs(mesh.n_nodes(), bs);
  CellValues cv(mesh.cell_type, order);
  double sum = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    cv.reinit(mesh, c);
    for (int q = 0; q < cv.n_points(); ++q) {
      const std::array<double, 3> u = exact(cv.point(q));
      double e2 = 0.0;
      for (int i = 0; i < bs; ++i) {
        double e = u[i];
        for (int a = 0; a < cv.n_nodes(); ++a) e -= u_h[dofs.dof(cv.node(a), i)] * cv.N(q, a);
        e2 += e * e;
      }
      sum += e2 * cv.JxW(q);
    }
  }
  return std::sqrt(sum);
}

double h1_seminorm_error(const grid::Mesh& mesh, const solver::Vector& u_h, int bs, const ExactGradient& exact_gradient,
                         int order) {
  check_size(mesh, u_h, bs);
  CellValues cv(mesh.cell_type, order);
  double sum = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    cv.reinit(mesh, c);
    for (int q = 0; q < cv.n_points(); ++q)
      sum += error_gradient(cv, q, u_h, DofMap(mesh.n_nodes(), bs), exact_gradient).squaredNorm() * cv.JxW(q);
  }
  return std::sqrt(sum);
}

double energy_error(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& per_material_id,
                    const solver::Vector& u_h, const ExactGradient& exact_gradient, int order) {
  check_size(mesh, u_h, mesh.dim);
  CellValues cv(mesh.cell_type, order);
  double sum = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    cv.reinit(mesh, c);
    auto it = per_material_id.find(mesh.cell_material[c]);
    if (it == per_material_id.end())
      throw std::runtime_error("no material parameters given for material " +
                               material_label(mesh, mesh.cell_material[c]));
    for (int q = 0; q < cv.n_points(); ++q) {
      // σ(e):ε(e) = 2 W(∇e) for a quadratic energy density.
      const Tensor H = error_gradient(cv, q, u_h, DofMap(mesh.n_nodes(), mesh.dim), exact_gradient);
      sum += 2.0 * it->second.energy_density(H) * cv.JxW(q);
    }
  }
  return std::sqrt(sum);
}

NodalError nodal_error(const grid::Mesh& mesh, const solver::Vector& u_h, int block_size, const ExactValue& exact,
                       int components) {
  const int d = block_size, nc = std::min(components, block_size);
  double err = 0, ref = 0;
  for (int i = 0; i < mesh.n_nodes(); ++i) {
    const std::array<double, 3> v = exact(mesh.nodes[i]);
    for (int k = 0; k < nc; ++k) {
      err = std::max(err, std::fabs(u_h[i * d + k] - v[k]));
      ref = std::max(ref, std::fabs(v[k]));
    }
  }
  return {err, ref};
}

double relative_stress_spread(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& per_material_id,
                              const solver::Vector& u_h) {
  const auto stress = cell_stress(mesh, per_material_id, u_h);
  double spread = 0, scale = 0;
  if (stress.empty()) return 0.0;
  for (int k = 0; k < 6; ++k) scale = std::max(scale, std::fabs(stress[0][k]));
  for (const auto& s : stress)
    for (int k = 0; k < 6; ++k) spread = std::max(spread, std::fabs(s[k] - stress[0][k]));
  return scale > 0 ? spread / scale : spread;
}

}  // namespace cmg::contact
