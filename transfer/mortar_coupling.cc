#include "transfer/mortar_coupling.hh"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <string>

#include "grid/reference_element.hh"
#include "transfer/detail/contact_search.hh"
#include "transfer/detail/dual_basis.hh"
#include "transfer/detail/face_geometry.hh"
#include "transfer/detail/gap_derivatives.hh"
#include "transfer/detail/polygon_clipping.hh"

namespace cmg::transfer {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// A quadrature point of a segment: where it sits on the slave and on the
/// master face, its weight (including the slave area element) and the gap
/// vector Φ(x) − x.
struct IntegrationPoint {
  Vec2 xi;
  double w;
  int master;
  Vec2 eta;
  Vec3 gap;
  /// m/(n·m): how the gap along the unit projection direction n changes
  /// with the relative motion of the surfaces, m the master face's unit
  /// normal at η (see MortarCoupling::constraint_directions()).
  Vec3 rate;
  Vec3 n;  ///< the unit projection direction (the slave's normal field at ξ)
};

/// The segment integration of one slave face against its candidate master
/// faces (steps 2–3 of the algorithm in the header).
class SegmentIntegrator {
 public:
  SegmentIntegrator(const Surface& slave, const Surface& master, const std::vector<grid::Point>& normals,
                    const MortarOptions& options, double search_distance, MortarStatistics& stats)
      : search_distance_(search_distance),
        slave_(slave),
        master_(master),
        normals_(normals),
        options_(options),
        stats_(stats),
        rule_(
            grid::quadrature_rule(slave.dim == 2 ? grid::Shape::line2 : grid::Shape::tri3, options.quadrature_order)) {
    geometry_.reserve(master.n_faces());
    centre_normal_.reserve(master.n_faces());
    for (int f = 0; f < master.n_faces(); ++f) {
      geometry_.push_back(FaceGeometry::of(master, f));
      centre_normal_.push_back(geometry_.back().normal(geometry_.back().centre()));
    }
  }

  const FaceGeometry& master_geometry(int m) const { return geometry_[m]; }

  /// Integration points of slave face s against master faces `masters`.
  void integrate(int s, const int* masters, int n_masters, std::vector<IntegrationPoint>& out) {
    out.clear();
    cache_.clear();
    const FaceGeometry g = FaceGeometry::of(slave_, s, &normals_);
    if (g.dim == 2)
      integrate_2d(g, masters, n_masters, out);
    else
      integrate_3d(g, masters, n_masters, out);
  }

 private:
  bool opposing(const Vec3& slave_normal, int m) const {
    return !options_.require_opposing_normals || centre_normal_[m].dot(slave_normal) < 0;
  }

  // Maps a slave point x_s(ξ) along the normal field onto master face m.
  bool add_point(const FaceGeometry& g, const Vec2& xi, double w, int m, std::vector<IntegrationPoint>& out) const {
    const Vec3 xs = g.point(xi);
    const Vec3 nh = g.field_normal(xi);
    const FaceProjection pm = intersect_ray(geometry_[m], xs, nh);
    if (!pm.converged) {
      ++stats_.lost_points;
      return false;
    }
    const Vec3 n = nh.normalized();
    const Vec3 mn = geometry_[m].normal(pm.xi).normalized();
    // Where the faces meet at a grazing angle (|n·m| < 0.2, about 78°)
    // the projection's derivative blows up; the frozen direction n is the
    // tamer linearisation there.
    const double c = n.dot(mn);
    const Vec3 rate = std::fabs(c) >= 0.2 ? Vec3(mn / c) : n;
    out.push_back({xi, w, m, pm.xi, geometry_[m].point(pm.xi) - xs, rate, n});
    return true;
  }

  void integrate_2d(const FaceGeometry& g, const int* masters, int n_masters, std::vector<IntegrationPoint>& out) {
    const Vec3 n0 = g.normal(g.centre());
    const double jac = (g.X[1] - g.X[0]).norm() / 2;  // dΓ/dξ
    for (int i = 0; i < n_masters; ++i) {
      const int m = masters[i];
      if (!opposing(n0, m)) continue;
      double a[2], t[2];
      bool ok = true;
      for (int k = 0; k < 2 && ok; ++k) {
        const Projected p = project_vertex(g, m, k);
        ok = p.ok;
        a[k] = p.xi[0];
        t[k] = p.t;
      }
      if (!ok) {
        ++stats_.projection_failures;
        continue;
      }
      if (beyond_search_distance(t, 2)) continue;
      const double lo = std::max(-1.0, std::min(a[0], a[1]));
      const double hi = std::min(1.0, std::max(a[0], a[1]));
      if (!(hi - lo > 2 * options_.min_relative_area)) continue;
      ++stats_.overlapping_pairs;
      ++stats_.segments;
      const double half = (hi - lo) / 2, mid = (hi + lo) / 2;
      for (std::size_t q = 0; q < rule_.points.size(); ++q)
        add_point(g, Vec2(mid + half * rule_.points[q][0], 0.0), rule_.weights[q] * half * jac, m, out);
    }
  }

  void integrate_3d(const FaceGeometry& g, const int* masters, int n_masters, std::vector<IntegrationPoint>& out) {
    // The auxiliary plane: through the face centre, normal to the face there.
    const Vec3 c = g.point(g.centre());
    const Vec3 n0 = g.normal(g.centre()).normalized();
    Vec3 t1 = g.X[1] - g.X[0];
    t1 = (t1 - t1.dot(n0) * n0).normalized();
    const Vec3 t2 = n0.cross(t1);
    auto to_plane = [&](const Vec3& x) {
      const Vec3 d = x - c;
      return PlanePoint{d.dot(t1), d.dot(t2)};
    };

    std::array<PlaneTriangle, 2> slave_tris;
    int n_slave_tris = 1;
    if (g.n == 3) {
      slave_tris[0] = {to_plane(g.X[0]), to_plane(g.X[1]), to_plane(g.X[2])};
    } else {
      const std::array<PlanePoint, 4> q = {to_plane(g.X[0]), to_plane(g.X[1]), to_plane(g.X[2]), to_plane(g.X[3])};
      if (!split_quadrilateral(q, slave_tris)) return;  // folded in its own plane: no area
      n_slave_tris = 2;
    }
    double plane_area = 0;
    for (int k = 0; k < n_slave_tris; ++k) plane_area += std::fabs(signed_area2(slave_tris[k])) / 2;
    const double min_area = options_.min_relative_area * plane_area;

    std::vector<PlanePoint> poly;
    for (int i = 0; i < n_masters; ++i) {
      const int m = masters[i];
      if (!opposing(n0, m)) continue;
      const FaceGeometry& gm = geometry_[m];
      std::array<PlanePoint, 4> mp;
      double t[4];
      bool ok = true;
      for (int k = 0; k < gm.n && ok; ++k) {
        const Projected p = project_vertex(g, m, k);
        ok = p.ok;
        mp[k] = to_plane(g.point(p.xi));
        t[k] = p.t;
      }
      if (!ok) {
        ++stats_.projection_failures;
        continue;
      }
      if (beyond_search_distance(t, gm.n)) continue;
      std::array<PlaneTriangle, 2> master_tris;
      int n_master_tris = 1;
      if (gm.n == 3) {
        master_tris[0] = {mp[0], mp[1], mp[2]};
      } else {
        if (!split_quadrilateral(mp, master_tris)) continue;
        n_master_tris = 2;
      }
      bool overlap = false;
      for (int a = 0; a < n_slave_tris; ++a)
        for (int b = 0; b < n_master_tris; ++b) {
          intersect_triangles(slave_tris[a], master_tris[b], poly);
          for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
            const PlaneTriangle tri = {poly[0], poly[k], poly[k + 1]};
            const double area2 = signed_area2(tri);  // > 0: poly is counterclockwise
            if (!(area2 / 2 > min_area)) continue;
            overlap = true;
            ++stats_.segments;
            integrate_triangle(g, tri, area2, c, t1, t2, n0, m, out);
          }
        }
      if (overlap) ++stats_.overlapping_pairs;
    }
  }

  // The Gauss rule on one integration triangle of the plane, mapped to the
  // slave face along n0 (weight × dΓ/dA = 1/|n̂_s·n0|) and on to master m.
  void integrate_triangle(const FaceGeometry& g, const PlaneTriangle& tri, double area2, const Vec3& c, const Vec3& t1,
                          const Vec3& t2, const Vec3& n0, int m, std::vector<IntegrationPoint>& out) const {
    for (std::size_t q = 0; q < rule_.points.size(); ++q) {
      const double r = rule_.points[q][0], s = rule_.points[q][1];
      const double y0 = tri[0][0] + r * (tri[1][0] - tri[0][0]) + s * (tri[2][0] - tri[0][0]);
      const double y1 = tri[0][1] + r * (tri[1][1] - tri[0][1]) + s * (tri[2][1] - tri[0][1]);
      const FaceProjection ps = intersect_ray(g, c + y0 * t1 + y1 * t2, n0);
      const double cosine = ps.converged ? std::fabs(g.normal(ps.xi).normalized().dot(n0)) : 0.0;
      if (!(cosine > 1e-8)) {
        ++stats_.lost_points;
        continue;
      }
      add_point(g, ps.xi, rule_.weights[q] * area2 / cosine, m, out);
    }
  }

  // A master vertex projected onto the current slave face, by master node
  // (neighbouring candidate faces share vertices: project each once).
  struct Projected {
    int node;
    bool ok;
    Vec2 xi;
    double t;  // along the (unnormalised) normal field: ≥ the distance
  };
  Projected project_vertex(const FaceGeometry& g, int m, int k) {
    const int node = master_.face_node(m, k);
    for (const auto& p : cache_)
      if (p.node == node) return p;
    const FaceProjection p = project_along_normal_field(g, geometry_[m].X[k]);
    cache_.push_back({node, p.converged, p.xi, p.t});
    return cache_.back();
  }

  // A master face all of whose vertices lie farther than this along the
  // slave normals, on one side, is not coupled: the search distance means
  // a normal distance (the box search is only conservative).
  bool beyond_search_distance(const double* t, int n) const {
    bool above = true, below = true;
    for (int k = 0; k < n; ++k) above = above && t[k] > search_distance_, below = below && t[k] < -search_distance_;
    return above || below;
  }

  double search_distance_;
  const Surface& slave_;
  const Surface& master_;
  std::vector<Projected> cache_;
  const std::vector<grid::Point>& normals_;
  const MortarOptions& options_;
  MortarStatistics& stats_;
  const grid::QuadratureRule& rule_;
  std::vector<FaceGeometry> geometry_;  // master faces
  std::vector<Vec3> centre_normal_;     // master faces, unnormalised
};

double largest_face_diameter(const Surface& s) {
  double h = 0;
  for (int f = 0; f < s.n_faces(); ++f)
    for (int a = 0; a < s.nodes_per_face(); ++a)
      for (int b = a + 1; b < s.nodes_per_face(); ++b) {
        const auto &p = s.x[s.face_node(f, a)], &q = s.x[s.face_node(f, b)];
        h = std::max(h, std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
      }
  return h;
}

/// Faces of a surface that share an edge (2D: a node), for finding the
/// multiplier nodes nearest to a face.
class FaceNeighbours {
 public:
  explicit FaceNeighbours(const Surface& s) : s_(s), node_faces_(s.n_nodes()) {
    for (int f = 0; f < s.n_faces(); ++f)
      for (int k = 0; k < s.nodes_per_face(); ++k) node_faces_[s.face_node(f, k)].push_back(f);
  }

  /// The nodes with `eligible` of the faces nearest to face f in the face
  /// graph (f itself excluded; ties: all of them, ascending); empty if no
  /// face of f's connected component has one.
  std::vector<int> nearest_nodes(int f, const std::vector<char>& eligible) const {
    const int npf = s_.nodes_per_face(), shared = s_.dim - 1;
    std::vector<char> seen(s_.n_faces(), 0);
    std::vector<int> front = {f}, next, found;
    seen[f] = 1;
    while (!front.empty() && found.empty()) {
      next.clear();
      for (int g : front)
        for (int k = 0; k < npf; ++k)
          for (int h : node_faces_[s_.face_node(g, k)]) {
            if (seen[h] || common_nodes(g, h) < shared) continue;
            seen[h] = 1;
            next.push_back(h);
            for (int j = 0; j < npf; ++j)
              if (eligible[s_.face_node(h, j)]) found.push_back(s_.face_node(h, j));
          }
      front.swap(next);
    }
    std::sort(found.begin(), found.end());
    found.erase(std::unique(found.begin(), found.end()), found.end());
    return found;
  }

 private:
  int common_nodes(int f, int g) const {
    int n = 0;
    for (int a = 0; a < s_.nodes_per_face(); ++a)
      for (int b = 0; b < s_.nodes_per_face(); ++b) n += s_.face_node(f, a) == s_.face_node(g, b);
    return n;
  }

  const Surface& s_;
  std::vector<std::vector<int>> node_faces_;
};

/// The sums of step 4 of the algorithm in the header, face by face.
struct MortarSums {
  std::vector<Eigen::Triplet<double>> dt, mt;  // entries of D and M
  std::vector<Vec3> gap;                       // ∫φ_p (Φ(x) − x) dΓ per slave node
  std::vector<Vec3> direction;                 // ∫φ_p (n_p·n) m/(n·m) dΓ per slave node
  std::vector<double> covered;                 // ∫_covered N_p dΓ per slave node
  double overlap_area = 0.0;                   // Σ |ω| over the covered faces
};

/// Step 4 for one slave face at a time: its integration points against its
/// candidate master faces (from the SegmentIntegrator, lent), the local mass
/// matrix on the covered part ω, and the contributions of its multipliers to
/// D, M, the weighted gaps and the coverage.
class FaceAssembly {
 public:
  FaceAssembly(const Surface& slave, const Surface& master, const std::vector<grid::Point>& normals,
               const MortarOptions& options, SegmentIntegrator& integrator, std::size_t n_pairs)
      : slave_(slave),
        master_(master),
        normals_(normals),
        dual_(options.basis == MultiplierBasis::dual),
        min_relative_area_(options.min_relative_area),
        integrator_(integrator),
        npf_(slave.nodes_per_face()),
        mpf_(master.nodes_per_face()),
        shape_(grid::shape_of(slave.face_type)),
        master_shape_(grid::shape_of(master.face_type)) {
    const int ns = slave.n_nodes();
    sums_.dt.reserve(static_cast<std::size_t>(npf_) * ns);
    sums_.mt.reserve(n_pairs * npf_);  // about a quarter of the candidates overlap
    sums_.gap.assign(ns, Vec3::Zero());
    sums_.direction.assign(ns, Vec3::Zero());
    sums_.covered.assign(ns, 0.0);
  }

  /// Integrates slave face s against `masters` into the points, the local
  /// mass matrix and ∫N_a on ω; false if the face is not covered (beyond
  /// min_relative_area).
  bool integrate_face(int s, const std::vector<int>& masters) {
    integrator_.integrate(s, masters.data(), static_cast<int>(masters.size()), points_);
    if (points_.empty()) return false;
    // Local mass matrix and ∫N_i on the covered part ω of the face.
    Me_.setZero(npf_, npf_);
    de_.setZero(npf_);
    double N[4];
    for (const auto& q : points_) {
      face_shape(shape_, q.xi, N);
      for (int a = 0; a < npf_; ++a) {
        de_[a] += q.w * N[a];
        for (int b = 0; b < npf_; ++b) Me_(a, b) += q.w * N[a] * N[b];
      }
    }
    face_node_areas(slave_, s, face_nodal_);
    const double full = std::accumulate(face_nodal_, face_nodal_ + npf_, 0.0);
    return de_.sum() > min_relative_area_ * full;
  }

  /// The local mass matrix and ∫N_a on ω of the face last integrated.
  const LocalMatrix& mass() const { return Me_; }
  const LocalVector& covered_integrals() const { return de_; }

  /// The D, M and gap contributions of slave face s (the face last
  /// integrated), for the multipliers φ_r = Σ_b A(r,b) N_b of the slave
  /// nodes row_node[r] (zero rows: no multiplier); bnd marks the face's
  /// nodes on the removed rim.
  void assemble(int s, const LocalMatrix& A, const int* row_node, const char* bnd) {
    // D_e = (∫_ω φ_r N_b). Dual: by biorthogonality diagonal (plus the
    // columns of removed rim nodes) up to round-off; the other columns are
    // lumped into the diagonal, which makes that exact and keeps the row
    // sums (Σ_k M_pk = Σ_q D_pq) also on sliver faces.
    De_ = A * Me_;
    for (int r = 0; r < A.rows(); ++r)
      for (int b = 0; b < npf_; ++b) {
        const int q = slave_.face_node(s, b);
        if (dual_ && !bnd[b] && q != row_node[r]) De_(r, r) += De_(r, b), De_(r, b) = 0.0;
      }
    for (int r = 0; r < A.rows(); ++r)
      for (int b = 0; b < npf_; ++b)
        if (De_(r, b) != 0.0) sums_.dt.emplace_back(row_node[r], slave_.face_node(s, b), De_(r, b));
    assemble_master_blocks(A, row_node);
    if (points_out_) record_points(s, A, row_node);
  }

  /// Where the integration points go (keep_integration_points), or null.
  void keep_points(std::vector<GapPoint>* out) { points_out_ = out; }

  /// Coverage: a face whose segments add up to its area is fully covered
  /// (exact on flat faces, where ∫_ω N_a itself carries quadrature error
  /// if the face is not affine).
  void add_coverage(int s) {
    const double omega = de_.sum();
    const double full = std::accumulate(face_nodal_, face_nodal_ + npf_, 0.0);
    const bool whole = omega >= (1 - 1e-10) * full;
    for (int a = 0; a < npf_; ++a) sums_.covered[slave_.face_node(s, a)] += whole ? face_nodal_[a] : de_[a];
    sums_.overlap_area += omega;
  }

  const MortarSums& sums() const { return sums_; }

 private:
  // M and the weighted gap, one local block per master face (the points
  // come grouped by master face).
  void assemble_master_blocks(const LocalMatrix& A, const int* row_node) {
    double N[4], phi[4], Nm[4];
    for (std::size_t k = 0; k < points_.size();) {
      const int m = points_[k].master;
      block_.setZero(A.rows(), mpf_);
      for (; k < points_.size() && points_[k].master == m; ++k) {
        const auto& q = points_[k];
        face_shape(shape_, q.xi, N);
        face_shape(master_shape_, q.eta, Nm);
        for (int r = 0; r < A.rows(); ++r) {
          phi[r] = 0;
          for (int b = 0; b < npf_; ++b) phi[r] += A(r, b) * N[b];
          sums_.gap[row_node[r]] += q.w * phi[r] * q.gap;
          const grid::Point& np = normals_[row_node[r]];
          sums_.direction[row_node[r]] += q.w * phi[r] * (np[0] * q.n[0] + np[1] * q.n[1] + np[2] * q.n[2]) * q.rate;
          for (int b = 0; b < mpf_; ++b) block_(r, b) += q.w * phi[r] * Nm[b];
        }
      }
      for (int r = 0; r < A.rows(); ++r)
        for (int b = 0; b < mpf_; ++b)
          if (block_(r, b) != 0.0) sums_.mt.emplace_back(row_node[r], master_.face_node(m, b), block_(r, b));
    }
  }

  void record_points(int s, const LocalMatrix& A, const int* row_node) {
    double N[4];
    for (const auto& q : points_) {
      face_shape(shape_, q.xi, N);
      GapPoint p;
      p.slave_face = s;
      p.master_face = q.master;
      p.xi = {q.xi[0], q.xi[1]};
      p.eta = {q.eta[0], q.eta[1]};
      p.w = q.w;
      p.n_rows = static_cast<int>(A.rows());
      for (int r = 0; r < A.rows(); ++r) {
        p.row[r] = row_node[r];
        for (int b = 0; b < npf_; ++b) p.phi[r] += A(r, b) * N[b];
      }
      points_out_->push_back(p);
    }
  }

  const Surface& slave_;
  const Surface& master_;
  const std::vector<grid::Point>& normals_;  // n_p of the slave nodes
  const bool dual_;
  const double min_relative_area_;
  SegmentIntegrator& integrator_;
  const int npf_, mpf_;
  const grid::Shape shape_, master_shape_;
  std::vector<IntegrationPoint> points_;
  LocalMatrix Me_, De_, block_;
  LocalVector de_;
  double face_nodal_[4] = {0, 0, 0, 0};
  MortarSums sums_;
  std::vector<GapPoint>* points_out_ = nullptr;
};

/// A covered face whose nodes all lie on the removed rim, with its candidate
/// master faces.
using RimFace = std::pair<int, std::vector<int>>;

/// The pass over the candidate pairs (grouped by slave face): every covered
/// face with a node that can carry a multiplier is assembled with its own
/// multiplier basis; the rim-only faces (boundary = remove) are returned
/// for assemble_rim_faces, which needs the multiplier nodes first.
std::vector<RimFace> assemble_faces(const std::vector<std::array<int, 2>>& pairs, const Surface& slave,
                                    const MortarOptions& options, const std::vector<char>& on_boundary,
                                    FaceAssembly& assembly, MortarStatistics& stats) {
  const int npf = slave.nodes_per_face();
  const bool dual = options.basis == MultiplierBasis::dual;
  const bool remove = options.boundary == SurfaceBoundary::remove;
  std::vector<RimFace> rim_only;
  std::vector<int> masters;
  LocalMatrix A;
  for (std::size_t i = 0; i < pairs.size();) {
    const int s = pairs[i][0];
    masters.clear();
    for (; i < pairs.size() && pairs[i][0] == s; ++i) masters.push_back(pairs[i][1]);
    char bnd[4] = {0, 0, 0, 0};
    int n_rim = 0;
    if (remove)
      for (int a = 0; a < npf; ++a) n_rim += bnd[a] = on_boundary[slave.face_node(s, a)];
    if (n_rim == npf) {
      rim_only.emplace_back(s, masters);
      continue;
    }
    if (!assembly.integrate_face(s, masters)) continue;

    // Multiplier basis φ = A N, biorthogonal on ω; on a sliver ω (mass
    // matrix too ill-conditioned for that) φ = N with D lumped.
    if (dual) {
      if (!dual_coefficients(assembly.mass(), assembly.covered_integrals(), A)) {
        ++stats.sliver_faces;
        A.setIdentity(npf, npf);
      }
    } else {
      A.setIdentity(npf, npf);
    }
    if (remove) remove_boundary_multipliers(A, bnd);
    int rows[4];
    for (int a = 0; a < npf; ++a) rows[a] = slave.face_node(s, a);
    assembly.assemble(s, A, rows, bnd);
    assembly.add_coverage(s);
  }
  return rim_only;
}

/// Faces with only rim nodes (remove): their multiplier is the constant 1,
/// shared in equal parts by the nearest slave nodes that carry a
/// multiplier (dual_basis.hh, boundary modification), so that the
/// multiplier space still contains the constants on every covered face.
void assemble_rim_faces(const std::vector<RimFace>& rim_only, const Surface& slave,
                        const std::vector<char>& on_boundary, FaceAssembly& assembly, MortarStatistics& stats) {
  const int ns = slave.n_nodes(), npf = slave.nodes_per_face();
  std::vector<double> diagonal(ns, 0.0);
  for (const auto& t : assembly.sums().dt)
    if (t.row() == t.col()) diagonal[t.row()] += t.value();
  std::vector<char> carrier(ns, 0);
  for (int p = 0; p < ns; ++p) carrier[p] = !on_boundary[p] && diagonal[p] > 0;
  const FaceNeighbours neighbours(slave);
  const char all_rim[4] = {1, 1, 1, 1};
  LocalMatrix A;
  for (const auto& [s, masters] : rim_only) {
    if (!assembly.integrate_face(s, masters)) continue;
    const std::vector<int> hosts = neighbours.nearest_nodes(s, carrier);
    if (hosts.empty()) {
      ++stats.dropped_faces;  // no multiplier anywhere on its part of the surface
      continue;
    }
    ++stats.rim_faces;
    A.setConstant(1, npf, 1.0 / static_cast<double>(hosts.size()));
    for (int h : hosts) assembly.assemble(s, A, &h, all_rim);
    assembly.add_coverage(s);
  }
}

}  // namespace

MortarCoupling::MortarCoupling(Surface slave, Surface master, const MortarOptions& options)
    : slave_(std::move(slave)), master_(std::move(master)), options_(options) {
  validate_surface(slave_);
  validate_surface(master_);
  if (slave_.dim != master_.dim)
    throw std::invalid_argument("MortarCoupling: slave (" + slave_.source + ") is " + std::to_string(slave_.dim) +
                                "D, master (" + master_.source + ") is " + std::to_string(master_.dim) + "D");
  if (!(options_.search_distance >= 0))  // 0: the default; negative or NaN is a mistake
    throw std::invalid_argument(
        "MortarCoupling: the search distance must be >= 0 (0: the largest slave face "
        "diameter), got " +
        std::to_string(options_.search_distance));
  if (options_.quadrature_order < 1 || options_.quadrature_order > grid::max_quadrature_order)
    throw std::invalid_argument("MortarCoupling: quadrature order " + std::to_string(options_.quadrature_order) +
                                " not in [1, " + std::to_string(grid::max_quadrature_order) + "]");
  build();
}

MortarCoupling::MortarCoupling(const grid::Mesh& slave_mesh, const std::vector<std::string>& slave_boundaries,
                               const grid::Mesh& master_mesh, const std::vector<std::string>& master_boundaries,
                               const MortarOptions& options)
    : MortarCoupling(make_surface(slave_mesh, slave_boundaries), make_surface(master_mesh, master_boundaries),
                     options) {}

void MortarCoupling::build() {
  const int ns = slave_.n_nodes(), nm = master_.n_nodes();
  const bool remove = options_.boundary == SurfaceBoundary::remove;
  normals_ = averaged_normals(slave_);
  area_ = node_areas(slave_);
  on_boundary_ = boundary_nodes(slave_);

  auto t0 = Clock::now();
  search_distance_ = options_.search_distance > 0 ? options_.search_distance : largest_face_diameter(slave_);
  const std::vector<std::array<int, 2>> pairs = candidate_pairs(slave_, master_, search_distance_, &normals_);
  stats_.candidate_pairs = static_cast<long>(pairs.size());
  stats_.search_seconds = seconds_since(t0);

  t0 = Clock::now();
  SegmentIntegrator integrator(slave_, master_, normals_, options_, search_distance_, stats_);
  FaceAssembly assembly(slave_, master_, normals_, options_, integrator, pairs.size());
  if (options_.keep_integration_points) assembly.keep_points(&points_);
  const std::vector<RimFace> rim_only = assemble_faces(pairs, slave_, options_, on_boundary_, assembly, stats_);
  if (!rim_only.empty()) assemble_rim_faces(rim_only, slave_, on_boundary_, assembly, stats_);
  const MortarSums& sums = assembly.sums();
  overlap_area_ = sums.overlap_area;

  D_.resize(ns, ns);
  D_.setFromTriplets(sums.dt.begin(), sums.dt.end());
  M_.resize(ns, nm);
  M_.setFromTriplets(sums.mt.begin(), sums.mt.end());
  d_diag_.assign(ns, 0.0);
  for (int p = 0; p < ns; ++p) d_diag_[p] = D_.coeff(p, p);
  gap_.assign(ns, 0.0);
  gap_vector_.assign(ns, grid::Point{0, 0, 0});
  constraint_direction_.assign(ns, grid::Point{0, 0, 0});
  coverage_.assign(ns, 0.0);
  has_multiplier_.assign(ns, 0);
  for (int p = 0; p < ns; ++p) {
    const auto& n = normals_[p];
    const Vec3& g = sums.gap[p];
    gap_vector_[p] = {g[0], g[1], g[2]};
    const Vec3& r = sums.direction[p];
    constraint_direction_[p] = {r[0], r[1], r[2]};
    gap_[p] = n[0] * g[0] + n[1] * g[1] + n[2] * g[2];
    coverage_[p] = area_[p] > 0 ? sums.covered[p] / area_[p] : 0.0;
    has_multiplier_[p] = d_diag_[p] > 0 && !(remove && on_boundary_[p]);
    // Beyond the search distance the coverage is an artefact of where the
    // search stopped (header, has_multiplier()): no constraint there.
    if (has_multiplier_[p] && gap_[p] > search_distance_ * d_diag_[p]) {
      has_multiplier_[p] = 0;
      ++stats_.distant_nodes;
    }
  }
  stats_.integration_seconds = seconds_since(t0);
}

WeightedGapDerivatives MortarCoupling::weighted_gap_derivatives(const std::vector<double>& lambda) const {
  if (!options_.keep_integration_points)
    throw std::logic_error("MortarCoupling::weighted_gap_derivatives: built without keep_integration_points");
  if (lambda.size() != static_cast<std::size_t>(slave_.n_nodes()))
    throw std::invalid_argument("MortarCoupling::weighted_gap_derivatives: " + std::to_string(lambda.size()) +
                                " multipliers for " + std::to_string(slave_.n_nodes()) + " slave nodes");
  return transfer::weighted_gap_derivatives(slave_, master_, normals_, points_, lambda);
}

std::string MortarCoupling::summary() const {
  const auto& st = stats_;
  char buf[1024];
  std::snprintf(
      buf, sizeof buf,
      "mortar coupling: slave %s (%d %s faces, %d nodes), master %s (%d faces, %d nodes); "
      "%s basis, surface boundary %s, quadrature order %d; %ld candidate pairs, %ld "
      "overlapping, %ld segments, overlap area %.6g; %ld projection failures, %ld lost "
      "points, %ld sliver faces, %ld rim faces, %ld dropped faces, %ld nodes beyond the "
      "search distance %.4g; search %.3f s, integration %.3f s",
      slave_.source.c_str(), slave_.n_faces(), grid::name(slave_.face_type), slave_.n_nodes(), master_.source.c_str(),
      master_.n_faces(), master_.n_nodes(), options_.basis == MultiplierBasis::dual ? "dual" : "standard",
      options_.boundary == SurfaceBoundary::keep ? "kept" : "removed", options_.quadrature_order, st.candidate_pairs,
      st.overlapping_pairs, st.segments, overlap_area_, st.projection_failures, st.lost_points, st.sliver_faces,
      st.rim_faces, st.dropped_faces, st.distant_nodes, search_distance_, st.search_seconds, st.integration_seconds);
  return buf;
}

}  // namespace cmg::transfer
