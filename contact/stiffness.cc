#include "contact/stiffness.hh"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "contact/detail/dof_map.hh"
#include "contact/detail/element_kernels.hh"
#include "contact/detail/fe_values.hh"
#include "contact/sparsity.hh"
#include "grid/reference_element.hh"

namespace cmg::contact {

std::string material_label(const grid::Mesh& mesh, int id) {
  for (const auto& [name, mid] : mesh.material_names)
    if (mid == id) return "\"" + name + "\" (id " + std::to_string(id) + ")";
  return "id " + std::to_string(id);
}

std::string material_name(const grid::Mesh& mesh, int id) {
  for (const auto& [name, mid] : mesh.material_names)
    if (mid == id) return name;
  return "id " + std::to_string(id);
}

namespace {

using namespace detail;

template <int D, int NN>
void laplace_kernel(const grid::Mesh& mesh, const std::map<int, double>& conductivity, solver::Matrix& A) {
  const auto ref = reference_gradients<D, NN>(mesh.cell_type);
  MaterialCache<double> material(mesh, conductivity);
  const DofMap dofs(mesh.n_nodes(), 1);
  // Cells in mesh order: gmsh writes them and refinement creates them
  // (children of a cell consecutive) in a spatially coherent order, so
  // consecutive cells touch nearby rows. Measured on the tri3 square at
  // 1.4e6 nodes: 0.27 s, against 0.45 s with the cells sorted by their
  // smallest node (the order used before).
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const int* nodes = mesh.cells.data() + static_cast<size_t>(c) * NN;
    const double k = material(mesh.cell_material[c]);
    double x[NN][D], g[NN][D], K[NN][NN] = {};
    load_coordinates<D, NN>(mesh, nodes, x);
    for (int q = 0; q < ref.n_q; ++q) {
      const double w = k * physical_gradients(ref, q, x, g);
      if (!(w > 0.0) || !std::isfinite(w)) throw degenerate(mesh, c);
      for (int a = 0; a < NN; ++a)
        for (int b = 0; b < NN; ++b) {
          double s = 0.0;
          for (int j = 0; j < D; ++j) s += g[a][j] * g[b][j];
          K[a][b] += w * s;
        }
    }
    scatter<NN, 1>(dofs, nodes, K, A);
  }
}

template <int D, int NN>
void elasticity_kernel(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& materials,
                       solver::Matrix& A) {
  const auto ref = reference_gradients<D, NN>(mesh.cell_type);
  MaterialCache<LinearElasticMaterial> material(mesh, materials);
  const DofMap dofs(mesh.n_nodes(), D);
  int last_id = 0;
  bool first = true;
  double lambda = 0.0, mu = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const int* nodes = mesh.cells.data() + static_cast<size_t>(c) * NN;
    const int id = mesh.cell_material[c];
    if (first || id != last_id) {
      first = false;
      const LinearElasticMaterial& m = material(id);
      lambda = m.lambda(), mu = m.mu(), last_id = id;
    }
    double x[NN][D], g[NN][D], K[NN * D][NN * D] = {};
    load_coordinates<D, NN>(mesh, nodes, x);
    for (int q = 0; q < ref.n_q; ++q) {
      const double w = physical_gradients(ref, q, x, g);
      if (!(w > 0.0) || !std::isfinite(w)) throw degenerate(mesh, c);
      const double wl = w * lambda, wm = w * mu;
      // K_(a,i),(b,j) = w (λ g_a,i g_b,j + μ g_a,j g_b,i + μ δ_ij g_a·g_b)
      for (int a = 0; a < NN; ++a)
        for (int b = a; b < NN; ++b) {
          double dot = 0.0;
          for (int j = 0; j < D; ++j) dot += g[a][j] * g[b][j];
          for (int i = 0; i < D; ++i) {
            for (int j = 0; j < D; ++j) K[a * D + i][b * D + j] += wl * g[a][i] * g[b][j] + wm * g[a][j] * g[b][i];
            K[a * D + i][b * D + i] += wm * dot;
          }
        }
    }
    // Mirror the upper triangle: the rounding of the two halves differs, and
    // solvers (CG, symmetric Gauss-Seidel, CHOLMOD on one triangle) want A
    // symmetric to the last bit.
    for (int r = 0; r < NN * D; ++r)
      for (int s = r + 1; s < NN * D; ++s) K[s][r] = K[r][s];
    scatter<NN, D>(dofs, nodes, K, A);
  }
}

}  // namespace

void add_laplace_stiffness(const grid::Mesh& mesh, const std::map<int, double>& conductivity, solver::Matrix& A) {
  check_square(mesh, 1, A);
  for (const auto& [id, k] : conductivity)
    if (!(k > 0.0) || !std::isfinite(k))
      throw std::runtime_error("conductivity of material " + material_label(mesh, id) +
                               " must be positive and finite, got " + std::to_string(k));
  switch (mesh.cell_type) {
    case grid::CellType::tri3:
      return laplace_kernel<2, 3>(mesh, conductivity, A);
    case grid::CellType::quad4:
      return laplace_kernel<2, 4>(mesh, conductivity, A);
    case grid::CellType::tet4:
      return laplace_kernel<3, 4>(mesh, conductivity, A);
    case grid::CellType::hex8:
      return laplace_kernel<3, 8>(mesh, conductivity, A);
  }
}

void add_elasticity_stiffness(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& materials,
                              solver::Matrix& A) {
  check_square(mesh, mesh.dim, A);
  for (const auto& [id, m] : materials) m.validate(material_name(mesh, id));
  switch (mesh.cell_type) {
    case grid::CellType::tri3:
      return elasticity_kernel<2, 3>(mesh, materials, A);
    case grid::CellType::quad4:
      return elasticity_kernel<2, 4>(mesh, materials, A);
    case grid::CellType::tet4:
      return elasticity_kernel<3, 4>(mesh, materials, A);
    case grid::CellType::hex8:
      return elasticity_kernel<3, 8>(mesh, materials, A);
  }
}

}  // namespace cmg::contact
