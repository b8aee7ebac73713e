#include "contact/postprocess.hh"

#include <cmath>
#include <stdexcept>

#include "contact/detail/dof_map.hh"
#include "contact/detail/fe_values.hh"
#include "contact/stiffness.hh"

namespace cmg::contact {

namespace {

const LinearElasticMaterial& lookup(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& m, int id) {
  auto it = m.find(id);
  if (it == m.end())
    throw std::runtime_error("no material parameters given for material " + material_label(mesh, id) + " of " +
                             mesh_label(mesh));
  return it->second;
}

void check_size(const grid::Mesh& mesh, const solver::Vector& u) {
  if (u.size() != static_cast<long>(mesh.n_nodes()) * mesh.dim)
    throw std::invalid_argument("displacement has " + std::to_string(u.size()) + " entries for " +
                                std::to_string(mesh.n_nodes()) + " nodes in " + std::to_string(mesh.dim) + "D");
}

// H_ij = Σ_a u_a,i ∂N_a/∂x_j at point q (third row/column zero in 2D).
Tensor displacement_gradient(const CellValues& cv, int q, const solver::Vector& u) {
  const int d = cv.dim();
  const DofMap dofs(static_cast<int>(u.size()) / d, d);
  Tensor H = Tensor::Zero();
  for (int a = 0; a < cv.n_nodes(); ++a)
    for (int i = 0; i < d; ++i) {
      const double ua = u[dofs.dof(cv.node(a), i)];
      for (int j = 0; j < d; ++j) H(i, j) += ua * cv.grad(q, a, j);
    }
  return H;
}

}  // namespace

const std::array<const char*, 6>& stress_component_names() {
  static const std::array<const char*, 6> names{"xx", "yy", "zz", "yz", "xz", "xy"};
  return names;
}

double von_mises(const Stress& s) {
  const double a = s[0] - s[1], b = s[1] - s[2], c = s[2] - s[0];
  return std::sqrt(0.5 * (a * a + b * b + c * c) + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
}

std::vector<Stress> cell_stress(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& per_material_id,
                                const solver::Vector& u) {
  check_size(mesh, u);
  std::vector<Stress> out(mesh.n_cells());
  CellValues cv(mesh.cell_type, 0);  // one point: the centroid on every shape
  for (int c = 0; c < mesh.n_cells(); ++c) {
    cv.reinit(mesh, c);
    const auto& m = lookup(mesh, per_material_id, mesh.cell_material[c]);
    // Through the energy interface: a later hyperelastic material gives its
    // first Piola-Kirchhoff stress here.
    const Tensor s = m.first_derivative(displacement_gradient(cv, 0, u));
    out[c] = {s(0, 0), s(1, 1), s(2, 2), s(1, 2), s(0, 2), s(0, 1)};
  }
  return out;
}

double strain_energy(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& per_material_id,
                     const solver::Vector& u) {
  check_size(mesh, u);
  const bool simplex = mesh.cell_type == grid::CellType::tri3 || mesh.cell_type == grid::CellType::tet4;
  CellValues cv(mesh.cell_type, simplex ? 0 : 2);  // exact for |∇u|² on affine cells
  double e = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    cv.reinit(mesh, c);
    const auto& m = lookup(mesh, per_material_id, mesh.cell_material[c]);
    for (int q = 0; q < cv.n_points(); ++q) e += m.energy_density(displacement_gradient(cv, q, u)) * cv.JxW(q);
  }
  return e;
}

double potential_energy(const LinearSystem& s, const solver::Vector& x) {
  return 0.5 * x.dot(s.A * x) - s.b.dot(x) + s.energy_offset;
}

}  // namespace cmg::contact
