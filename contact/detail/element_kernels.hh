// The compile-time-sized pieces of the element loops over P1 (tri3, tet4)
// and Q1 (quad4, hex8) cells, shared by the linear stiffness assembly
// (stiffness.cc) and the hyperelastic energy assembly
// (hyperelastic_energy.cc): reference gradients at the quadrature points,
// physical gradients and weights, the material of a cell by id, and the
// scatter of an element matrix into the fixed block pattern. Internal to
// contact/ (not installed).
#pragma once

#include <cassert>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "contact/detail/dof_map.hh"
#include "contact/detail/fe_values.hh"
#include "contact/stiffness.hh"
#include "grid/mesh.hh"
#include "grid/reference_element.hh"
#include "solver/types.hh"

namespace cmg::contact::detail {

// Reference gradients at the stiffness quadrature points of one cell type.
template <int D, int NN>
struct ReferenceGradients {
  int n_q = 0;
  double w[8];
  double dN[8][NN][D];
};

template <int D, int NN>
ReferenceGradients<D, NN> reference_gradients(grid::CellType type) {
  const grid::Shape s = grid::shape_of(type);
  const bool simplex = s == grid::Shape::tri3 || s == grid::Shape::tet4;
  // Simplex: gradients are constant, one point carries the whole volume.
  // Q1: 2 Gauss points per direction integrate ∇N_a·∇N_b exactly on parallelograms.
  const auto& rule = grid::quadrature_rule(s, simplex ? 0 : 2);
  ReferenceGradients<D, NN> r;
  r.n_q = static_cast<int>(rule.points.size());
  assert(r.n_q <= 8);
  for (int q = 0; q < r.n_q; ++q) {
    r.w[q] = rule.weights[q];
    grid::shape_gradients(s, rule.points[q], &r.dN[q][0][0]);
  }
  return r;
}

// Inverse of the D×D Jacobian (row-major); returns det J. Inline: it runs
// once per cell and quadrature point.
template <int D>
inline double invert_jacobian(const double (&J)[D * D], double (&Jinv)[D * D]) {
  if constexpr (D == 2) {
    const double det = J[0] * J[3] - J[1] * J[2], r = 1.0 / det;
    Jinv[0] = J[3] * r, Jinv[1] = -J[1] * r, Jinv[2] = -J[2] * r, Jinv[3] = J[0] * r;
    return det;
  } else {
    const double c00 = J[4] * J[8] - J[5] * J[7], c01 = J[5] * J[6] - J[3] * J[8], c02 = J[3] * J[7] - J[4] * J[6];
    const double det = J[0] * c00 + J[1] * c01 + J[2] * c02, r = 1.0 / det;
    Jinv[0] = c00 * r, Jinv[3] = c01 * r, Jinv[6] = c02 * r;
    Jinv[1] = (J[2] * J[7] - J[1] * J[8]) * r, Jinv[2] = (J[1] * J[5] - J[2] * J[4]) * r;
    Jinv[4] = (J[0] * J[8] - J[2] * J[6]) * r, Jinv[5] = (J[2] * J[3] - J[0] * J[5]) * r;
    Jinv[7] = (J[1] * J[6] - J[0] * J[7]) * r, Jinv[8] = (J[0] * J[4] - J[1] * J[3]) * r;
    return det;
  }
}

// Physical gradients g[a][j] and weight |det J| w_q at point q.
template <int D, int NN>
double physical_gradients(const ReferenceGradients<D, NN>& r, int q, const double (&x)[NN][D], double (&g)[NN][D]) {
  double J[D * D] = {}, Jinv[D * D];
  for (int a = 0; a < NN; ++a)
    for (int i = 0; i < D; ++i)
      for (int j = 0; j < D; ++j) J[i * D + j] += x[a][i] * r.dN[q][a][j];
  const double det = invert_jacobian<D>(J, Jinv);
  for (int a = 0; a < NN; ++a)
    for (int j = 0; j < D; ++j) {
      double s = 0.0;
      for (int k = 0; k < D; ++k) s += r.dN[q][a][k] * Jinv[k * D + j];
      g[a][j] = s;
    }
  return r.w[q] * std::abs(det);
}

// Material parameters by id; cells are usually grouped by material, so the
// last id is remembered and the map is searched only when it changes.
template <class Value>
class MaterialCache {
 public:
  MaterialCache(const grid::Mesh& mesh, const std::map<int, Value>& map) : mesh_(mesh), map_(map) {}
  const Value& operator()(int id) {
    if (id != last_id_ || !last_) {
      auto it = map_.find(id);
      if (it == map_.end())
        throw std::runtime_error("no material parameters given for material " + material_label(mesh_, id) + " of " +
                                 mesh_label(mesh_));
      last_id_ = id;
      last_ = &it->second;
    }
    return *last_;
  }

 private:
  const grid::Mesh& mesh_;
  const std::map<int, Value>& map_;
  int last_id_ = 0;
  const Value* last_ = nullptr;
};

// Adds the element matrix K (NN*B square, node-major) of the cell with the
// given nodes into the block pattern of A. A node's row holds its few
// neighbours (7 in a regular triangulation, about 15 for tetrahedra, 27 for
// hexahedra), sorted: with the cell's nodes sorted too, one forward walk
// along each row finds all NN columns (a linear scan per column beat
// bisection; the walk beats the scans on hexahedra, 0.79x the time on a
// 60³ hex8 cube, and ties on simplices, where the loop waits on memory).
template <int NN, int B>
void scatter(const DofMap& dofs, const int* nodes, const double (&K)[NN * B][NN * B], solver::Matrix& A) {
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  double* val = A.valuePtr();
  // The cell's local nodes in increasing column order (insertion sort: NN ≤ 8).
  int order[NN], col[NN];
  for (int a = 0; a < NN; ++a) {
    const int c = dofs.first_dof(nodes[a]);
    int p = a;
    for (; p > 0 && col[p - 1] > c; --p) col[p] = col[p - 1], order[p] = order[p - 1];
    col[p] = c, order[p] = a;
  }
  for (int a = 0; a < NN; ++a) {
    const int row0 = dofs.first_dof(nodes[a]);
    const int start = outer[row0];
    const int* cols = inner + start;
    const int len = outer[row0 + 1] - start;
    int k = 0;
    for (int s = 0; s < NN; ++s) {
      while (k < len && cols[k] != col[s]) k += B;
      if (k >= len) throw std::logic_error("stiffness assembly: matrix lacks the mesh's sparsity pattern");
      const int b = order[s];
      for (int i = 0; i < B; ++i) {
        double* dst = val + outer[row0 + i] + k;  // the B rows of a node share the column list
        for (int j = 0; j < B; ++j) dst[j] += K[a * B + i][b * B + j];
      }
    }
  }
}

template <int D, int NN>
void load_coordinates(const grid::Mesh& mesh, const int* nodes, double (&x)[NN][D]) {
  for (int a = 0; a < NN; ++a)
    for (int i = 0; i < D; ++i) x[a][i] = mesh.nodes[nodes[a]][i];
}

inline std::runtime_error degenerate(const grid::Mesh& mesh, int cell) {
  return std::runtime_error(mesh_label(mesh) + ": cell " + std::to_string(cell) +
                            " is degenerate (zero or non-finite Jacobian)");
}

inline void check_square(const grid::Mesh& mesh, int block, const solver::Matrix& A) {
  const long n = static_cast<long>(mesh.n_nodes()) * block;
  if (A.rows() != n || A.cols() != n || !A.isCompressed())
    throw std::logic_error("stiffness assembly: matrix is not the compressed " + std::to_string(n) +
                           "-square pattern of the mesh");
}

}  // namespace cmg::contact::detail
