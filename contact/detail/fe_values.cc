#include "contact/detail/fe_values.hh"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cmg::contact {

std::string mesh_label(const grid::Mesh& mesh) {
  return mesh.source.empty() ? std::string("mesh") : "mesh '" + mesh.source + "'";
}

double invert_small(int dim, const double* J, double* Jinv) {
  if (dim == 1) {
    Jinv[0] = 1.0 / J[0];
    return J[0];
  }
  if (dim == 2) {
    const double det = J[0] * J[3] - J[1] * J[2];
    const double r = 1.0 / det;
    Jinv[0] = J[3] * r, Jinv[1] = -J[1] * r;
    Jinv[2] = -J[2] * r, Jinv[3] = J[0] * r;
    return det;
  }
  const double c00 = J[4] * J[8] - J[5] * J[7];
  const double c01 = J[5] * J[6] - J[3] * J[8];
  const double c02 = J[3] * J[7] - J[4] * J[6];
  const double det = J[0] * c00 + J[1] * c01 + J[2] * c02;
  const double r = 1.0 / det;
  Jinv[0] = c00 * r;
  Jinv[1] = (J[2] * J[7] - J[1] * J[8]) * r;
  Jinv[2] = (J[1] * J[5] - J[2] * J[4]) * r;
  Jinv[3] = c01 * r;
  Jinv[4] = (J[0] * J[8] - J[2] * J[6]) * r;
  Jinv[5] = (J[2] * J[3] - J[0] * J[5]) * r;
  Jinv[6] = c02 * r;
  Jinv[7] = (J[1] * J[6] - J[0] * J[7]) * r;
  Jinv[8] = (J[0] * J[4] - J[1] * J[3]) * r;
  return det;
}

namespace {

void reference_data(grid::Shape s, int order, int& n_q, std::vector<double>& w, std::vector<double>& N,
                    std::vector<double>& dN) {
  const auto& rule = grid::quadrature_rule(s, order);
  const int nn = grid::shape_nodes(s), dim = grid::shape_dimension(s);
  n_q = static_cast<int>(rule.points.size());
  w = rule.weights;
  N.resize(n_q * nn);
  dN.resize(n_q * nn * dim);
  for (int q = 0; q < n_q; ++q) {
    grid::shape_values(s, rule.points[q], &N[q * nn]);
    grid::shape_gradients(s, rule.points[q], &dN[q * nn * dim]);
  }
}

}  // namespace

CellValues::CellValues(grid::CellType type, int order)
    : dim_(grid::cell_dimension(type)), n_n_(grid::nodes_per_cell(type)) {
  reference_data(grid::shape_of(type), order, n_q_, weights_, N_, dN_ref_);
  jxw_.resize(n_q_);
  grad_.resize(n_q_ * n_n_ * dim_);
  x_.resize(n_q_);
}

void CellValues::reinit(const grid::Mesh& mesh, int cell) {
  const int d = dim_, nn = n_n_;
  for (int a = 0; a < nn; ++a) nodes_[a] = mesh.cell_node(cell, a);
  for (int q = 0; q < n_q_; ++q) {
    const double* dN = &dN_ref_[q * nn * d];
    double J[9] = {}, Jinv[9];
    grid::Point x{0, 0, 0};
    for (int a = 0; a < nn; ++a) {
      const grid::Point& p = mesh.nodes[nodes_[a]];
      const double Na = N_[q * nn + a];
      for (int i = 0; i < 3; ++i) x[i] += Na * p[i];
      for (int i = 0; i < d; ++i)
        for (int j = 0; j < d; ++j) J[i * d + j] += p[i] * dN[a * d + j];
    }
    const double det = invert_small(d, J, Jinv);
    if (!(std::abs(det) > 0.0) || !std::isfinite(det))
      throw std::runtime_error(mesh_label(mesh) + ": cell " + std::to_string(cell) + " is degenerate (zero Jacobian)");
    x_[q] = x;
    jxw_[q] = weights_[q] * std::abs(det);
    // ∇N_a = J^{-T} ∇̂N_a.
    for (int a = 0; a < nn; ++a)
      for (int j = 0; j < d; ++j) {
        double s = 0.0;
        for (int k = 0; k < d; ++k) s += dN[a * d + k] * Jinv[k * d + j];
        grad_[(q * nn + a) * d + j] = s;
      }
  }
}

FacetValues::FacetValues(grid::FacetType type, int order)
    : dim_(grid::shape_dimension(grid::shape_of(type))), n_n_(grid::nodes_per_facet(type)) {
  reference_data(grid::shape_of(type), order, n_q_, weights_, N_, dN_ref_);
  jxw_.resize(n_q_);
  x_.resize(n_q_);
}

void FacetValues::reinit(const grid::Mesh& mesh, int facet) {
  const int nn = n_n_, d = dim_;
  for (int a = 0; a < nn; ++a) nodes_[a] = mesh.facet_node(facet, a);
  for (int q = 0; q < n_q_; ++q) {
    const double* dN = &dN_ref_[q * nn * d];
    double t[2][3] = {};  // tangents ∂x/∂ξ_j
    grid::Point x{0, 0, 0};
    for (int a = 0; a < nn; ++a) {
      const grid::Point& p = mesh.nodes[nodes_[a]];
      for (int i = 0; i < 3; ++i) {
        x[i] += N_[q * nn + a] * p[i];
        for (int j = 0; j < d; ++j) t[j][i] += p[i] * dN[a * d + j];
      }
    }
    double measure;
    if (d == 1) {
      measure = std::sqrt(t[0][0] * t[0][0] + t[0][1] * t[0][1] + t[0][2] * t[0][2]);
    } else {
      const double n0 = t[0][1] * t[1][2] - t[0][2] * t[1][1];
      const double n1 = t[0][2] * t[1][0] - t[0][0] * t[1][2];
      const double n2 = t[0][0] * t[1][1] - t[0][1] * t[1][0];
      measure = std::sqrt(n0 * n0 + n1 * n1 + n2 * n2);
    }
    if (!(measure > 0.0))
      throw std::runtime_error(mesh_label(mesh) + ": boundary facet " + std::to_string(facet) +
                               " is degenerate (zero measure)");
    x_[q] = x;
    jxw_[q] = weights_[q] * measure;
  }
}

}  // namespace cmg::contact
