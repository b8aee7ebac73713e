#include "contact/boundary_conditions.hh"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "contact/detail/dof_map.hh"
#include "contact/detail/fe_values.hh"
#include "contact/sparsity.hh"

namespace cmg::contact {

namespace {

/// A load or Dirichlet value that is NaN or infinite would spread through
/// the solution silently: refuse it where it is evaluated, with the place.
/// `component` < 0: a scalar datum (no component named).
void check_finite(double v, const char* what, const std::string& where, int component, const Expression& e,
                  const grid::Point& x) {
  if (std::isfinite(v)) return;
  throw std::runtime_error(
      fmt::format("{}{}{}: the expression '{}' is {} at ({}, {}, {})", what, where.empty() ? "" : " " + where,
                  component < 0 ? std::string() : fmt::format(", component {}", "xyz"[component]),
                  e.text().empty() ? fmt::format("{}", e.constant_value()) : e.text(), v, x[0], x[1], x[2]));
}

const char* component_name(int c) { return c == 0 ? "x" : (c == 1 ? "y" : "z"); }

void check_components(const BoundaryCondition& bc, int block_size) {
  if (bc.motion && bc.kind != BoundaryCondition::Kind::dirichlet)
    throw std::runtime_error("boundary \"" + bc.boundary + "\": a rigid motion is Dirichlet data, not Neumann data");
  if (bc.motion && (bc.value[0] || bc.value[1] || bc.value[2]))
    throw std::runtime_error("boundary \"" + bc.boundary +
                             "\": give either the displacement components or a rigid motion, not both");
  if (bc.motion && block_size == 1)
    throw std::runtime_error("boundary \"" + bc.boundary + "\": a rigid motion needs a displacement field");
  for (int c = block_size; c < 3; ++c)
    if (bc.value[c])
      throw std::runtime_error("boundary \"" + bc.boundary + "\": component " + component_name(c) +
                               " given, but the problem has " + std::to_string(block_size) + " component(s) per node");
}

}  // namespace

int boundary_tag(const grid::Mesh& mesh, const std::string& name) {
  auto it = mesh.boundary_names.find(name);
  if (it != mesh.boundary_names.end()) return it->second;
  std::string known;
  for (const auto& [n, tag] : mesh.boundary_names) known += (known.empty() ? "" : ", ") + n;
  throw std::runtime_error("boundary \"" + name + "\" is not in the " + mesh_label(mesh) +
                           " (it has: " + (known.empty() ? "no named boundaries" : known) + ")");
}

DirichletData dirichlet_data(const grid::Mesh& mesh, const std::vector<BoundaryCondition>& bcs, int block_size) {
  const DofMap dofs(mesh.n_nodes(), block_size);
  DirichletData d;
  d.fixed.assign(dofs.n_dofs(), 0);
  d.values = solver::Vector::Zero(dofs.n_dofs());
  d.source.assign(dofs.n_dofs(), -1);

  // Nodes of no cell: nothing but this determines them.
  std::vector<char> used(mesh.n_nodes(), 0);
  for (int v : mesh.cells) used[v] = 1;
  for (int i = 0; i < mesh.n_nodes(); ++i)
    if (!used[i])
      for (int c = 0; c < block_size; ++c) d.fixed[dofs.dof(i, c)] = 1;

  const int npf = grid::nodes_per_facet(grid::facet_type(mesh.cell_type));
  std::vector<int> mark(mesh.n_nodes(), -1);
  for (size_t k = 0; k < bcs.size(); ++k) {
    const BoundaryCondition& bc = bcs[k];
    if (bc.kind != BoundaryCondition::Kind::dirichlet) continue;
    check_components(bc, block_size);
    const int tag = boundary_tag(mesh, bc.boundary);
    for (int f = 0; f < mesh.n_facets(); ++f) {
      if (mesh.facet_tag[f] != tag) continue;
      for (int a = 0; a < npf; ++a) {
        const int node = mesh.facet_node(f, a);
        if (mark[node] == static_cast<int>(k)) continue;  // once per condition
        mark[node] = static_cast<int>(k);
        const grid::Point& p = mesh.nodes[node];
        for (int c = 0; c < block_size; ++c)
          if (bc.motion) {
            d.fixed[dofs.dof(node, c)] = 1;
            d.source[dofs.dof(node, c)] = static_cast<int>(k);
            d.values[dofs.dof(node, c)] = rigid_displacement(*bc.motion, p, 1.0, c);
          } else if (bc.value[c]) {
            d.fixed[dofs.dof(node, c)] = 1;
            d.source[dofs.dof(node, c)] = static_cast<int>(k);
            d.values[dofs.dof(node, c)] = (*bc.value[c])(p[0], p[1], p[2]);
            check_finite(d.values[dofs.dof(node, c)], "the Dirichlet data of", "'" + bc.boundary + "'",
                         block_size == 1 ? -1 : c, *bc.value[c], p);
          }
      }
    }
  }
  return d;
}

double rigid_displacement(const RigidMotion& motion, const grid::Point& x, double t, int c) {
  return motion.to_current(x, t)[c] - x[c];
}

void add_neumann_load(const grid::Mesh& mesh, const std::vector<BoundaryCondition>& bcs, int block_size,
                      solver::Vector& b) {
  const DofMap dofs(mesh.n_nodes(), block_size);
  // Degree 3: two Gauss points on a line, enough for P1 with smooth data.
  FacetValues fv(grid::facet_type(mesh.cell_type), 3);
  for (const BoundaryCondition& bc : bcs) {
    if (bc.kind != BoundaryCondition::Kind::neumann) continue;
    check_components(bc, block_size);
    const int tag = boundary_tag(mesh, bc.boundary);
    bool any = false;
    for (int c = 0; c < block_size; ++c)
      any = any || (bc.value[c] && !(bc.value[c]->is_constant() && bc.value[c]->constant_value() == 0.0));
    if (!any) continue;
    for (int f = 0; f < mesh.n_facets(); ++f) {
      if (mesh.facet_tag[f] != tag) continue;
      fv.reinit(mesh, f);
      for (int q = 0; q < fv.n_points(); ++q) {
        const grid::Point& x = fv.point(q);
        for (int c = 0; c < block_size; ++c) {
          if (!bc.value[c]) continue;
          const double tc = (*bc.value[c])(x[0], x[1], x[2]);
          check_finite(tc, "the Neumann data of", "'" + bc.boundary + "'", block_size == 1 ? -1 : c, *bc.value[c], x);
          const double t = tc * fv.JxW(q);
          for (int a = 0; a < fv.n_nodes(); ++a) b[dofs.dof(fv.node(a), c)] += t * fv.N(q, a);
        }
      }
    }
  }
}

namespace {

// |det J| of a simplex (2 × its area, 6 × its volume); NaN-safe checks by the caller.
double simplex_det(const grid::Mesh& mesh, const int* v) {
  const grid::Point &p0 = mesh.nodes[v[0]], &p1 = mesh.nodes[v[1]], &p2 = mesh.nodes[v[2]];
  const double a[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
  const double c[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
  if (mesh.dim == 2) return std::abs(a[0] * c[1] - a[1] * c[0]);
  const grid::Point& p3 = mesh.nodes[v[3]];
  const double d[3] = {p3[0] - p0[0], p3[1] - p0[1], p3[2] - p0[2]};
  return std::abs(a[0] * (c[1] * d[2] - c[2] * d[1]) - a[1] * (c[0] * d[2] - c[2] * d[0]) +
                  a[2] * (c[0] * d[1] - c[1] * d[0]));
}

}  // namespace

void add_volume_load(const grid::Mesh& mesh, const VectorExpression& f, int block_size, solver::Vector& b) {
  if (f.is_zero()) return;
  const DofMap dofs(mesh.n_nodes(), block_size);
  const bool simplex = mesh.cell_type == grid::CellType::tri3 || mesh.cell_type == grid::CellType::tet4;
  const bool constant = f.is_constant();
  double fc[3] = {f[0].constant_value(), f[1].constant_value(), f[2].constant_value()};
  if (constant && mesh.n_cells() > 0)  // a constant is the same everywhere: report it at the first node
    for (int k = 0; k < block_size; ++k)
      check_finite(fc[k], block_size == 1 ? "the source" : "the body force", "", block_size == 1 ? -1 : k, f[k],
                   mesh.nodes[mesh.cells[0]]);
  if (constant && simplex) {
    // ∫_T N_a = |T| / (d + 1) = |det J| / (d! (d + 1)): no quadrature needed,
    // and the cells in mesh order (as the stiffness loop, stiffness.cc).
    const int npc = mesh.dim + 1;
    const double scale = mesh.dim == 2 ? 1.0 / 6.0 : 1.0 / 24.0;
    for (int c = 0; c < mesh.n_cells(); ++c) {
      const int* v = mesh.cells.data() + static_cast<size_t>(c) * npc;
      const double det = simplex_det(mesh, v);
      if (!(det > 0.0) || !std::isfinite(det))
        throw std::runtime_error(mesh_label(mesh) + ": cell " + std::to_string(c) + " is degenerate (zero Jacobian)");
      for (int k = 0; k < block_size; ++k) {
        const double t = fc[k] * det * scale;
        for (int a = 0; a < npc; ++a) b[dofs.dof(v[a], k)] += t;
      }
    }
    return;
  }
  // Constant data need only integrals of N_a: exact with 2 points per
  // direction on bilinear/trilinear cells. Variable data: degree 2 on
  // simplices and 3 (2 points per direction) on Q1 keep the P1/Q1 L2 order.
  const int order = simplex ? 2 : (constant ? 2 : 3);
  CellValues cv(mesh.cell_type, order);
  for (int c = 0; c < mesh.n_cells(); ++c) {
    cv.reinit(mesh, c);
    for (int q = 0; q < cv.n_points(); ++q) {
      const grid::Point& x = cv.point(q);
      for (int k = 0; k < block_size; ++k) {
        const double fk = constant ? fc[k] : f[k](x[0], x[1], x[2]);
        if (!constant)
          check_finite(fk, block_size == 1 ? "the source" : "the body force", "", block_size == 1 ? -1 : k, f[k], x);
        const double v = fk * cv.JxW(q);
        if (v == 0.0) continue;
        for (int a = 0; a < cv.n_nodes(); ++a) b[dofs.dof(cv.node(a), k)] += v * cv.N(q, a);
      }
    }
  }
}

double apply_dirichlet(solver::Matrix& A, solver::Vector& b, const solver::DofMask& fixed, const solver::Vector& g,
                       long offset_rows) {
  const int n = static_cast<int>(A.rows());
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  double* val = A.valuePtr();
  double offset = 0.0;
  // Row by row: each step reads and writes only row i, so one pass suffices
  // (column j of row i is still the original K_ij when b_i is corrected).
  for (int i = 0; i < n; ++i) {
    if (fixed[i]) {
      double kgg = 0.0;
      for (int p = outer[i]; p < outer[i + 1]; ++p) {
        const int j = inner[p];
        if (fixed[j]) kgg += val[p] * g[j];
        val[p] = (j == i) ? 1.0 : 0.0;
      }
      if (offset_rows < 0 || i < offset_rows) offset += 0.5 * g[i] * kgg + 0.5 * g[i] * g[i] - b[i] * g[i];
      b[i] = g[i];
    } else {
      double s = 0.0;
      for (int p = outer[i]; p < outer[i + 1]; ++p) {
        const int j = inner[p];
        if (fixed[j]) {
          s += val[p] * g[j];
          val[p] = 0.0;
        }
      }
      b[i] -= s;
    }
  }
  return offset;
}

}  // namespace cmg::contact
