#include "contact/signorini.hh"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cmg::contact {
namespace {

using grid::Point;

double dot3(const Point& a, const Point& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// Orthonormal frame with first axis n (columns of Q).
std::array<double, 9> frame_with_first_axis(const Point& n, int d) {
  std::array<double, 9> q{};
  Point t1, t2;
  if (d == 2) {
    t1 = {-n[1], n[0], 0.0};
    t2 = {0, 0, 1};
  } else {
    // Cross with the coordinate axis least aligned with n.
    int k = 0;
    for (int j = 1; j < 3; ++j)
      if (std::fabs(n[j]) < std::fabs(n[k])) k = j;
    Point a{0, 0, 0};
    a[k] = 1;
    t1 = {a[1] * n[2] - a[2] * n[1], a[2] * n[0] - a[0] * n[2], a[0] * n[1] - a[1] * n[0]};
    const double l = std::sqrt(dot3(t1, t1));
    for (double& v : t1) v /= l;
    t2 = {n[1] * t1[2] - n[2] * t1[1], n[2] * t1[0] - n[0] * t1[2], n[0] * t1[1] - n[1] * t1[0]};
  }
  for (int r = 0; r < 3; ++r) {
    q[3 * r + 0] = n[r];
    q[3 * r + 1] = t1[r];
    q[3 * r + 2] = t2[r];
  }
  return q;
}

/// The node's frame: no rotation where n is a coordinate axis (a bound on
/// that component), else the rotated frame with first axis n. Dirichlet
/// components are only compatible with the unrotated case.
void choose_frame(ContactNode& c, const solver::DofMask& fixed, int d_, const Point& x) {
  const int p = c.node;
  int n_fixed = 0;
  for (int k = 0; k < d_; ++k) n_fixed += fixed[d_ * p + k] ? 1 : 0;
  // A coordinate axis: no rotation.
  int axis = -1;
  for (int k = 0; k < d_; ++k)
    if (std::fabs(std::fabs(c.normal[k]) - 1.0) < 1e-12) axis = k;
  if (axis >= 0) {
    c.rotated = false;
    c.component = axis;
    c.sign = c.normal[axis] > 0 ? 1.0 : -1.0;
    if (fixed[d_ * p + axis])
      throw std::runtime_error(
          fmt::format("contact node {} ({}, {}, {}) has its constrained component {} fixed by Dirichlet data", p, x[0],
                      x[1], x[2], "xyz"[axis]));
  } else {
    if (n_fixed > 0)
      throw std::runtime_error(
          fmt::format("contact node {} ({}, {}, {}) has Dirichlet components and a contact normal ({:.3g}, "
                      "{:.3g}, {:.3g}) "
                      "that is no coordinate axis: remove it from the contact or the Dirichlet boundary",
                      p, x[0], x[1], x[2], c.normal[0], c.normal[1], c.normal[2]));
    c.rotated = true;
    c.component = 0;
    c.sign = 1.0;
    c.frame = frame_with_first_axis(c.normal, d_);
  }
}

}  // namespace

SignoriniContact::SignoriniContact(const grid::Mesh& mesh, const std::vector<std::string>& contact_boundaries,
                                   const Obstacle& obstacle, const solver::DofMask& fixed, int block_size,
                                   const SignoriniOptions& options)
    : d_(block_size) {
  if (d_ != mesh.dim)
    throw std::runtime_error("Signorini contact needs an elasticity problem (block size = dimension)");
  // A distance ≤ 0 would leave every node out: contact silently off.
  if (!(options.search_distance > 0))
    throw std::invalid_argument(fmt::format("the search distance must be positive, got {}", options.search_distance));
  const BoundaryNodes bn = boundary_nodes(mesh, contact_boundaries);
  int n_penetrating = 0;
  int deepest = -1;
  for (std::size_t i = 0; i < bn.nodes.size(); ++i) {
    const int p = bn.nodes[i];
    const Point& x = mesh.nodes[p];
    const double dist = obstacle.distance(x);
    int n_fixed = 0;
    for (int k = 0; k < d_; ++k) n_fixed += fixed[d_ * p + k] ? 1 : 0;
    if (n_fixed == d_) continue;  // a fully fixed node cannot move: no constraint
    if (dist > options.search_distance) {
      outside_nodes_.push_back(p);
      outside_areas_.push_back(bn.area[i]);
      continue;
    }
    Point g = obstacle.gradient(x);
    if (d_ == 2) g[2] = 0;
    const double gl = std::sqrt(dot3(g, g));
    if (!(gl > 0) || !std::isfinite(gl))
      throw std::runtime_error(fmt::format("the obstacle ({}) has no usable gradient at node {} ({}, {}, {})",
                                           obstacle.describe(), p, x[0], x[1], x[2]));
    ContactNode c;
    c.node = p;
    c.normal = {-g[0] / gl, -g[1] / gl, -g[2] / gl};
    c.gap = dist / gl;
    c.area = bn.area[i];
    c.outer_normal = bn.outer_normal[i];
    choose_frame(c, fixed, d_, x);
    if (c.gap < 0) {
      ++n_penetrating;
      if (-c.gap > max_penetration_) {
        max_penetration_ = -c.gap;
        deepest = p;
        deepest_node_ = p;
      }
    }
    nodes_.push_back(c);
  }
  if (n_penetrating > 0 && !options.allow_initial_penetration) {
    const Point& x = mesh.nodes[deepest];
    throw std::runtime_error(
        fmt::format("the obstacle ({}) penetrates the body in the initial configuration at {} nodes of the "
                    "contact boundary, "
                    "deepest by {:.6g} at node {} ({:.6g}, {:.6g}, {:.6g}); move the obstacle or set "
                    "obstacle.allow_initial_penetration = true",
                    obstacle.describe(), n_penetrating, max_penetration_, deepest, x[0], x[1], x[2]));
  }
}

SignoriniContact::SignoriniContact(int n_nodes_total, const std::vector<int>& nodes,
                                   const std::vector<grid::Point>& normals, const std::vector<double>& gaps,
                                   const std::vector<double>& areas, const solver::DofMask& fixed, int block_size,
                                   bool glued)
    : d_(block_size), glued_(glued) {
  if (static_cast<long>(fixed.size()) != static_cast<long>(n_nodes_total) * d_)
    throw std::logic_error("SignoriniContact: the Dirichlet mask does not fit the number of nodes");
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    ContactNode c;
    c.node = nodes[i];
    Point n = normals[i];
    if (d_ == 2) n[2] = 0;
    const double l = std::sqrt(dot3(n, n));
    if (!(l > 0)) throw std::runtime_error(fmt::format("constraint at node {} has no normal", nodes[i]));
    c.normal = {n[0] / l, n[1] / l, n[2] / l};
    c.gap = gaps[i];
    c.area = areas[i];
    c.outer_normal = c.normal;
    int n_fixed = 0;
    for (int k = 0; k < d_; ++k) n_fixed += fixed[d_ * c.node + k] ? 1 : 0;
    if (n_fixed == d_) continue;
    if (glued_ && n_fixed > 0)
      throw std::runtime_error(
          fmt::format("glued interface node {} has Dirichlet components: use the crosspoint modification "
                      "(no multipliers on the slave surface's rim) or move the Dirichlet boundary",
                      c.node));
    if (!glued_) choose_frame(c, fixed, d_, Point{0, 0, 0});
    if (!glued_ && -c.gap > max_penetration_) {
      max_penetration_ = -c.gap;
      deepest_node_ = c.node;
    }
    nodes_.push_back(c);
  }
}

int SignoriniContact::n_rotated() const {
  int n = 0;
  for (const auto& c : nodes_) n += c.rotated ? 1 : 0;
  return n;
}

void SignoriniContact::rotate_system(solver::Matrix& A, solver::Vector& b) const {
  const int d = d_;
  const int n_nodes = static_cast<int>(A.rows() / d);
  int max_node = -1;
  for (const auto& c : nodes_) max_node = std::max(max_node, c.node);
  if (A.rows() != A.cols() || A.rows() != static_cast<long>(d) * n_nodes || max_node >= n_nodes || b.size() != A.rows())
    throw std::logic_error("rotate_system: the matrix or vector does not fit the contact nodes");
  if (n_rotated() == 0) return;
  if (!A.isCompressed()) A.makeCompressed();  // the loop below reads the CSR arrays
  std::vector<int> frame_of(n_nodes, -1);
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    if (nodes_[i].rotated) frame_of[nodes_[i].node] = static_cast<int>(i);
  const int* outer = A.outerIndexPtr();
  const int* col = A.innerIndexPtr();
  double* val = A.valuePtr();
  auto Q = [&](int node, int r, int c) { return nodes_[frame_of[node]].frame[3 * r + c]; };
  double B[3][3], C[3][3];
  for (int i = 0; i < n_nodes; ++i) {
    const int len = outer[d * i + 1] - outer[d * i];
    for (int k = 1; k < d; ++k)
      if (outer[d * i + k + 1] - outer[d * i + k] != len)
        throw std::logic_error("rotate_system: the matrix has no block pattern");
    for (int m = 0; m < len; m += d) {
      const int j = col[outer[d * i] + m] / d;
      const bool ri = frame_of[i] >= 0, rj = frame_of[j] >= 0;
      if (!ri && !rj) continue;
      for (int k = 0; k < d; ++k)
        for (int l = 0; l < d; ++l) {
          const int pos = outer[d * i + k] + m + l;
          if (col[pos] != d * j + l) throw std::logic_error("rotate_system: the matrix has no block pattern");
          B[k][l] = val[pos];
        }
      // C = Q_iᵀ B Q_j.
      for (int k = 0; k < d; ++k)
        for (int l = 0; l < d; ++l) {
          double s = 0;
          for (int a = 0; a < d; ++a) s += (ri ? Q(i, a, k) : (a == k)) * B[a][l];
          C[k][l] = s;
        }
      for (int k = 0; k < d; ++k)
        for (int l = 0; l < d; ++l) {
          double s = 0;
          for (int a = 0; a < d; ++a) s += C[k][a] * (rj ? Q(j, a, l) : (a == l));
          val[outer[d * i + k] + m + l] = s;
        }
    }
  }
  to_local(b);
}

solver::Matrix SignoriniContact::rotate_prolongation(const solver::Matrix& P) const {
  if (n_rotated() == 0) return P;
  const int d = d_;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(P.rows() + 9 * nodes_.size());
  std::vector<char> rotated(P.rows() / d, 0);
  for (const auto& c : nodes_)
    if (c.rotated) {
      rotated[c.node] = 1;
      for (int r = 0; r < d; ++r)
        for (int k = 0; k < d; ++k) t.emplace_back(d * c.node + r, d * c.node + k, c.frame[3 * k + r]);  // Qᵀ
    }
  for (int i = 0; i < static_cast<int>(rotated.size()); ++i)
    if (!rotated[i])
      for (int k = 0; k < d; ++k) t.emplace_back(d * i + k, d * i + k, 1.0);
  solver::Matrix Tt(P.rows(), P.rows());
  Tt.setFromTriplets(t.begin(), t.end());
  solver::Matrix R = Tt * P;
  R.prune(0.0);
  return R;
}

void SignoriniContact::to_local(solver::Vector& x) const {
  const int d = d_;
  for (const auto& c : nodes_) {
    if (!c.rotated) continue;
    double u[3] = {0, 0, 0}, v[3] = {0, 0, 0};
    for (int k = 0; k < d; ++k) u[k] = x[d * c.node + k];
    for (int k = 0; k < d; ++k)
      for (int r = 0; r < d; ++r) v[k] += c.frame[3 * r + k] * u[r];
    for (int k = 0; k < d; ++k) x[d * c.node + k] = v[k];
  }
}

void SignoriniContact::to_global(solver::Vector& x) const {
  const int d = d_;
  for (const auto& c : nodes_) {
    if (!c.rotated) continue;
    double u[3] = {0, 0, 0}, v[3] = {0, 0, 0};
    for (int k = 0; k < d; ++k) u[k] = x[d * c.node + k];
    for (int r = 0; r < d; ++r)
      for (int k = 0; k < d; ++k) v[r] += c.frame[3 * r + k] * u[k];
    for (int k = 0; k < d; ++k) x[d * c.node + k] = v[k];
  }
}

void SignoriniContact::bounds(const solver::DofMask& fixed, const solver::Vector& fixed_values, solver::Vector& lower,
                              solver::Vector& upper) const {
  const double inf = std::numeric_limits<double>::infinity();
  const long n = static_cast<long>(fixed.size());
  lower.setConstant(n, -inf);
  upper.setConstant(n, inf);
  for (long i = 0; i < n; ++i)
    if (fixed[i]) lower[i] = upper[i] = fixed_values[i];
  add_bounds(lower, upper);
}

void SignoriniContact::add_bounds(solver::Vector& lower, solver::Vector& upper) const {
  for (const auto& c : nodes_) {
    if (glued_) {
      for (int k = 0; k < d_; ++k)
        lower[static_cast<long>(d_) * c.node + k] = upper[static_cast<long>(d_) * c.node + k] = 0.0;
      continue;
    }
    const long dof = static_cast<long>(d_) * c.node + c.component;
    if (c.sign > 0)
      upper[dof] = c.gap;
    else
      lower[dof] = -c.gap;
  }
}

ContactSummary summarize_contact(const SignoriniContact& contact, const grid::Mesh& mesh, const solver::Vector& x_local,
                                 const solver::Vector& residual_local, double active_tolerance) {
  const int d = contact.block_size();
  ContactSummary s;
  const auto& nodes = contact.nodes();
  s.n_contact_nodes = static_cast<int>(nodes.size());
  s.pressure.assign(nodes.size(), 0.0);
  s.gap.assign(nodes.size(), 0.0);
  s.active.assign(nodes.size(), 0);
  Point centroid{0, 0, 0}, mean_normal{0, 0, 0};
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto& c = nodes[i];
    const long dof = static_cast<long>(d) * c.node + c.component;
    const double un = c.sign * x_local[dof];
    s.gap[i] = c.gap - un;
    const double mu = c.sign * residual_local[dof];  // ≥ 0 at an active node
    if (s.gap[i] <= active_tolerance) {
      s.active[i] = 1;
      ++s.n_active;
      s.pressure[i] = c.area > 0 ? mu / c.area : 0.0;
      s.max_pressure = std::max(s.max_pressure, s.pressure[i]);
      s.contact_area += c.area;
      for (int k = 0; k < 3; ++k) {
        s.total_force[k] -= mu * c.normal[k];
        centroid[k] += mesh.nodes[c.node][k];
        mean_normal[k] += c.normal[k];
      }
    }
  }
  if (s.n_active > 0) {
    for (double& v : centroid) v /= s.n_active;
    // Opposite normals (contact on two sides) have no common tangent plane:
    // then the radius is measured in space.
    const double l = std::sqrt(dot3(mean_normal, mean_normal));
    for (double& v : mean_normal) v = l > 1e-12 ? v / l : 0.0;
    s.mean_normal = mean_normal;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (!s.active[i]) continue;
      Point r;
      for (int k = 0; k < 3; ++k) r[k] = mesh.nodes[nodes[i].node][k] - centroid[k];
      const double rn = dot3(r, mean_normal);
      for (int k = 0; k < 3; ++k) r[k] -= rn * mean_normal[k];
      s.contact_radius = std::max(s.contact_radius, std::sqrt(dot3(r, r)));
    }
  }
  return s;
}

MissedObstacleNodes missed_obstacle_nodes(const std::vector<int>& nodes, const std::vector<double>& areas, int dim,
                                          const std::function<double(int)>& penetration, double extent,
                                          long n_checked) {
  MissedObstacleNodes out;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const int p = nodes[i];
    if (n_checked >= 0 && p >= n_checked) continue;
    const double depth = penetration(p);
    const double h = dim == 3 ? std::sqrt(areas[i]) : areas[i];
    if (!missed_by_search(depth, h, extent)) continue;
    ++out.count;
    if (depth > out.depth) out.depth = depth, out.node = p, out.face_size = h;
  }
  return out;
}

double obstacle_penetration(const Obstacle& obstacle, const Point& y, int dim) {
  const double dist = obstacle.distance(y);
  if (!(dist < 0.0)) return 0.0;
  Point g = obstacle.gradient(y);
  if (dim == 2) g[2] = 0.0;
  const double gl = std::sqrt(dot3(g, g));
  return gl > 0.0 && std::isfinite(gl) ? -dist / gl : -dist;
}

std::string missed_obstacle_nodes_message(long count, double depth, double face_size, long node, const Point& x,
                                          double search_distance) {
  return fmt::format(
      "after the solve {} nodes of the contact boundary that carry no constraint (farther than the search "
      "distance {:.4g} from the obstacle in the reference configuration) lie inside the obstacle, by up to {:.4g} "
      "(boundary face size about {:.4g} there) at node {} ({:.6g}, {:.6g}, {:.6g}): the search distance is shorter "
      "than the approach; raise search_distance",
      count, search_distance, depth, face_size, node, x[0], x[1], x[2]);
}

}  // namespace cmg::contact
