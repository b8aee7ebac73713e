#include "contact/rigid_modes.hh"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "contact/detail/dof_map.hh"

namespace cmg::contact {

namespace {

void check_block_size(const grid::Mesh& mesh, int block_size) {
  if (block_size != 1 && block_size != mesh.dim)
    throw std::invalid_argument("rigid modes: block size " + std::to_string(block_size) + " on a " +
                                std::to_string(mesh.dim) + "D mesh");
}

// Values of all modes at component c of a node at centred, scaled position p.
void mode_values(int dim, int block_size, const double* p, int c, double* r) {
  if (block_size == 1) {
    r[0] = 1.0;
    return;
  }
  if (dim == 2) {
    r[0] = c == 0, r[1] = c == 1;
    r[2] = c == 0 ? -p[1] : p[0];  // rotation (-y, x)
    return;
  }
  r[0] = c == 0, r[1] = c == 1, r[2] = c == 2;
  // e_k × p for k = x, y, z: (0,-z,y), (z,0,-x), (-y,x,0)
  r[3] = c == 0 ? 0.0 : (c == 1 ? -p[2] : p[1]);
  r[4] = c == 0 ? p[2] : (c == 1 ? 0.0 : -p[0]);
  r[5] = c == 0 ? -p[1] : (c == 1 ? p[0] : 0.0);
}

}  // namespace

int n_rigid_modes(const grid::Mesh& mesh, int block_size) {
  check_block_size(mesh, block_size);
  return block_size == 1 ? 1 : (mesh.dim == 2 ? 3 : 6);
}

Eigen::MatrixXd rigid_modes(const grid::Mesh& mesh, int block_size) {
  const int m = n_rigid_modes(mesh, block_size);
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const auto& p : mesh.nodes)
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
  const DofMap dofs(mesh.n_nodes(), block_size);
  Eigen::MatrixXd R(dofs.n_dofs(), m);
  double r[6];
  for (int n = 0; n < mesh.n_nodes(); ++n) {
    double p[3];
    for (int i = 0; i < 3; ++i) p[i] = mesh.nodes[n][i] - 0.5 * (lo[i] + hi[i]);
    for (int c = 0; c < block_size; ++c) {
      mode_values(mesh.dim, block_size, p, c, r);
      for (int k = 0; k < m; ++k) R(dofs.dof(n, c), k) = r[k];
    }
  }
  return R;
}

int n_fixed_rigid_modes(const grid::Mesh& mesh, const solver::DofMask& fixed, int block_size) {
  const int m = n_rigid_modes(mesh, block_size);
  const DofMap dofs(mesh.n_nodes(), block_size);
  const long n_dofs = dofs.n_dofs();
  if (static_cast<long>(fixed.size()) != n_dofs)
    throw std::invalid_argument("rigid modes: mask has " + std::to_string(fixed.size()) + " entries for " +
                                std::to_string(n_dofs) + " dofs");
  // Nodes of no cell are fixed by dirichlet_data but hold nothing in place;
  // counting them could hide a floating body.
  std::vector<char> used(mesh.n_nodes(), 0);
  for (int v : mesh.cells) used[v] = 1;
  auto is_fixed = [&](long dof) { return fixed[dof] && used[dofs.node(static_cast<int>(dof))]; };
  // Centre and scale of the nodes that carry a fixed dof.
  double centre[3] = {0, 0, 0};
  long count = 0;
  for (int n = 0; n < mesh.n_nodes(); ++n) {
    if (!used[n]) continue;
    bool any = false;
    for (int c = 0; c < block_size; ++c) any = any || fixed[dofs.dof(n, c)];
    if (!any) continue;
    for (int i = 0; i < 3; ++i) centre[i] += mesh.nodes[n][i];
    ++count;
  }
  if (count == 0) return 0;
  for (double& v : centre) v /= static_cast<double>(count);
  double scale = 0.0;
  for (long i = 0; i < n_dofs; ++i) {
    if (!is_fixed(i)) continue;
    const auto& p = mesh.nodes[dofs.node(static_cast<int>(i))];
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k) d2 += (p[k] - centre[k]) * (p[k] - centre[k]);
    scale = std::max(scale, d2);
  }
  scale = scale > 0.0 ? 1.0 / std::sqrt(scale) : 1.0;

  Eigen::Matrix<double, 6, 6> G = Eigen::Matrix<double, 6, 6>::Zero();
  double r[6];
  for (long i = 0; i < n_dofs; ++i) {
    if (!is_fixed(i)) continue;
    const auto& x = mesh.nodes[dofs.node(static_cast<int>(i))];
    const double p[3] = {(x[0] - centre[0]) * scale, (x[1] - centre[1]) * scale, (x[2] - centre[2]) * scale};
    mode_values(mesh.dim, block_size, p, dofs.component(static_cast<int>(i)), r);
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) G(a, b) += r[a] * r[b];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G.topLeftCorner(m, m), Eigen::EigenvaluesOnly);
  const auto& ev = es.eigenvalues();
  const double top = ev[m - 1];
  int rank = 0;
  for (int k = 0; k < m; ++k) rank += ev[k] > 1e-10 * top;
  return top > 0.0 ? rank : 0;
}

void check_rigid_modes_fixed(const grid::Mesh& mesh, const solver::DofMask& fixed, int block_size,
                             const std::vector<std::pair<int, int>>& glued) {
  const int m = n_rigid_modes(mesh, block_size);
  const std::string what = block_size == 1 ? "the constant functions" : "the rigid body motions";
  const int nb = mesh.n_bodies();
  if (nb == 1 || mesh.node_body.size() != mesh.nodes.size()) {
    const int k = n_fixed_rigid_modes(mesh, fixed, block_size);
    if (k == m) return;
    throw std::runtime_error("the problem is floating: the Dirichlet data do not fix " + what + " (" +
                             std::to_string(k) + " of " + std::to_string(m) + " fixed)");
  }
  // Bodies joined by glue form one unit (union-find on body indices).
  std::vector<int> unit(nb);
  for (int b = 0; b < nb; ++b) unit[b] = b;
  auto find = [&](int b) {
    while (unit[b] != b) b = unit[b] = unit[unit[b]];
    return b;
  };
  for (const auto& [a, b] : glued)
    if (a >= 0 && a < nb && b >= 0 && b < nb) unit[find(a)] = find(b);
  for (int root = 0; root < nb; ++root) {
    if (find(root) != root) continue;
    solver::DofMask unit_fixed(fixed.size(), 0);
    for (int p = 0; p < mesh.n_nodes(); ++p)
      if (find(mesh.node_body[p]) == root)
        for (int j = 0; j < block_size; ++j) unit_fixed[block_size * p + j] = fixed[block_size * p + j];
    const int k = n_fixed_rigid_modes(mesh, unit_fixed, block_size);
    if (k == m) continue;
    std::string names;
    for (int b = 0; b < nb; ++b)
      if (find(b) == root) names += (names.empty() ? "'" : ", '") + mesh.bodies[b].name + "'";
    const bool several = names.find(',') != std::string::npos;
    throw std::runtime_error("body " + names + (several ? " (glued together)" : "") +
                             " is floating: its Dirichlet data do not fix " + what + " (" + std::to_string(k) + " of " +
                             std::to_string(m) +
                             " fixed); contact does not hold a body (frictionless), only Dirichlet data or a glued "
                             "interface to a held body do");
  }
}

}  // namespace cmg::contact
