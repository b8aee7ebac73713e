// Shape function values, physical gradients and quadrature weights on one
// mesh cell or boundary facet, for the integrals that are not the stiffness
// matrix: loads, Neumann data, error norms, stresses.
//
// The map from the reference element (grid/reference_element.hh, gmsh
// conventions) is the isoparametric P1/Q1 map. The reference data of a
// shape and quadrature order are computed once in the constructor; reinit()
// does the per-cell work. Sizes are runtime values bounded by the largest
// element (hex8, 8 nodes), so nothing here allocates per cell.
//
// The stiffness assembly has its own compile-time-sized kernel (stiffness.cc):
// it runs 2e6 times at 1e6 dofs and is worth specialising.
#pragma once

#include <string>
#include <vector>

#include "grid/mesh.hh"
#include "grid/reference_element.hh"

namespace cmg::contact {

class CellValues {
 public:
  /// Quadrature exact to `order` (total degree on simplices, per variable on quad/hex).
  CellValues(grid::CellType type, int order);

  /// Throws std::runtime_error if the cell is degenerate (zero Jacobian).
  void reinit(const grid::Mesh& mesh, int cell);

  int n_points() const { return n_q_; }
  int n_nodes() const { return n_n_; }
  int dim() const { return dim_; }
  /// Quadrature weight times |det J| at point q.
  double JxW(int q) const { return jxw_[q]; }
  const grid::Point& point(int q) const { return x_[q]; }
  double N(int q, int a) const { return N_[q * n_n_ + a]; }
  /// ∂N_a/∂x_j at point q.
  double grad(int q, int a, int j) const { return grad_[(q * n_n_ + a) * dim_ + j]; }
  int node(int a) const { return nodes_[a]; }

 private:
  int dim_, n_n_, n_q_;
  std::vector<double> weights_, N_, dN_ref_;  // reference data
  std::vector<double> jxw_, grad_;            // per cell
  std::vector<grid::Point> x_;
  int nodes_[8];
};

/// Values and surface measure on a boundary facet (line2 in 2D, tri3/quad4 in 3D).
class FacetValues {
 public:
  FacetValues(grid::FacetType type, int order);

  /// Throws std::runtime_error if the facet is degenerate (zero measure).
  void reinit(const grid::Mesh& mesh, int facet);

  int n_points() const { return n_q_; }
  int n_nodes() const { return n_n_; }
  double JxW(int q) const { return jxw_[q]; }
  const grid::Point& point(int q) const { return x_[q]; }
  double N(int q, int a) const { return N_[q * n_n_ + a]; }
  int node(int a) const { return nodes_[a]; }

 private:
  int dim_, n_n_, n_q_;  // dim_ = facet dimension 1 or 2
  std::vector<double> weights_, N_, dN_ref_;
  std::vector<double> jxw_;
  std::vector<grid::Point> x_;
  int nodes_[4];
};

/// "mesh 'file.msh'" or just "mesh" when the mesh has no source, for messages.
std::string mesh_label(const grid::Mesh& mesh);

/// Inverse of a dim×dim matrix (row-major, dim 1..3); returns the determinant.
double invert_small(int dim, const double* J, double* Jinv);

}  // namespace cmg::contact
