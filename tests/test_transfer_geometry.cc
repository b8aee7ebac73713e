// The building blocks of the mortar transfer, tested alone: face shape
// functions against grid/, projections, triangle clipping (CGAL), the box
// search (CGAL) against brute force, dual basis coefficients against their
// closed forms, the boundary modification, surfaces from meshes.
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Intersections_2/Triangle_2_Triangle_2.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "grid/reference_element.hh"
#include "test_transfer_meshes.hh"
#include "transfer/detail/contact_search.hh"
#include "transfer/detail/dual_basis.hh"
#include "transfer/detail/face_geometry.hh"
#include "transfer/detail/polygon_clipping.hh"
#include "transfer/surface.hh"

using namespace cmg;
using namespace cmg::transfer;

TEST(TransferGeometry, FaceShapeMatchesGrid) {
  for (grid::Shape s : {grid::Shape::line2, grid::Shape::tri3, grid::Shape::quad4}) {
    const auto& rule = grid::quadrature_rule(s, 3);
    for (const auto& p : rule.points) {
      double N[4], Ng[4], dNg[8];
      Vec2 dN[4];
      face_shape(s, Vec2(p[0], p[1]), N, dN);
      grid::shape_values(s, p, Ng);
      grid::shape_gradients(s, p, dNg);
      const int dim = grid::shape_dimension(s);
      for (int k = 0; k < grid::shape_nodes(s); ++k) {
        EXPECT_NEAR(N[k], Ng[k], 1e-15);
        for (int j = 0; j < dim; ++j) EXPECT_NEAR(dN[k][j], dNg[k * dim + j], 1e-15);
      }
    }
  }
}

TEST(TransferGeometry, RayAndNormalFieldProjection) {
  // A warped quad: Newton must land exactly on the bilinear surface.
  Surface s;
  s.dim = 3;
  s.face_type = grid::FacetType::quad4;
  s.x = {{0, 0, 0}, {1, 0, 0.1}, {1.1, 1, -0.05}, {0, 0.9, 0.2}};
  s.faces = {0, 1, 2, 3};
  std::vector<grid::Point> normals(4, grid::Point{0.1, -0.2, 1.0});
  for (auto& n : normals) {
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& v : n) v /= l;
  }
  normals[2] = {0, 0, 1};
  const FaceGeometry g = FaceGeometry::of(s, 0, &normals);
  const Vec2 xi(0.3, -0.45);
  const Vec3 x = g.point(xi);
  const Vec3 d(0.2, 0.1, 1.0);
  const FaceProjection r = intersect_ray(g, x + 0.37 * d, d);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR((r.xi - xi).norm(), 0, 1e-13);
  EXPECT_NEAR(r.t, -0.37, 1e-13);
  const Vec3 p = x + 0.25 * g.field_normal(xi);
  const FaceProjection q = project_along_normal_field(g, p);
  ASSERT_TRUE(q.converged);
  EXPECT_NEAR((q.xi - xi).norm(), 0, 1e-12);
  EXPECT_NEAR(q.t, 0.25, 1e-12);
  // Outside the face (extrapolated) is fine too.
  const Vec3 p2 = g.point(Vec2(1.4, 0.2)) + 0.1 * g.field_normal(Vec2(1.4, 0.2));
  const FaceProjection q2 = project_along_normal_field(g, p2);
  ASSERT_TRUE(q2.converged);
  EXPECT_NEAR(q2.xi[0], 1.4, 1e-12);
  // A ray parallel to a flat face does not converge.
  Surface f = s;
  f.x = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  EXPECT_FALSE(intersect_ray(FaceGeometry::of(f, 0), Vec3(0.5, 0.5, 1), Vec3(1, 0, 0)).converged);
}

TEST(TransferGeometry, TriangleIntersection) {
  // Two opposite equilateral triangles around the origin: a regular hexagon
  // of 2/3 of a triangle's area.
  auto tri = [](double phase) {
    PlaneTriangle t;
    for (int k = 0; k < 3; ++k) t[k] = {std::cos(phase + 2 * M_PI * k / 3), std::sin(phase + 2 * M_PI * k / 3)};
    return t;
  };
  const PlaneTriangle a = tri(0), b = tri(M_PI);
  std::vector<PlanePoint> poly;
  intersect_triangles(a, b, poly);
  ASSERT_EQ(poly.size(), 6u);
  double area2 = 0;
  for (std::size_t k = 0; k < poly.size(); ++k)
    area2 += poly[k][0] * poly[(k + 1) % 6][1] - poly[k][1] * poly[(k + 1) % 6][0];
  EXPECT_GT(area2, 0);  // counterclockwise
  EXPECT_NEAR(area2 / 2, 2.0 / 3 * signed_area2(a) / 2, 1e-14);
  // Clockwise input, containment, touching at an edge, disjoint.
  const PlaneTriangle big = {{{0, 0}, {0, 4}, {4, 0}}};  // clockwise
  const PlaneTriangle small = {{{1, 1}, {2, 1}, {1, 2}}};
  intersect_triangles(big, small, poly);
  EXPECT_EQ(poly.size(), 3u);
  const PlaneTriangle neighbour = {{{0, 0}, {4, 0}, {0, -4}}};
  intersect_triangles(big, neighbour, poly);
  EXPECT_TRUE(poly.empty());
  const PlaneTriangle far = {{{10, 10}, {11, 10}, {10, 11}}};
  intersect_triangles(big, far, poly);
  EXPECT_TRUE(poly.empty());
}

// Slave and master edges on one grid line (from the tet4 patch test: the
// slave triangle lies in the master one, its edge BC on the master's
// hypotenuse up to round-off). CGAL's inexact-constructions intersection
// returned a non-convex quadrilateral with a wrong vertex here (7 % of the
// area lost); the clip must give the whole slave triangle.
TEST(TransferGeometry, TriangleIntersectionWithNearlyCollinearEdges) {
  const PlaneTriangle s = {{{-0.047619047619047561, -0.047619047619047616},
                            {0.095238095238095344, -0.047619047619047616},
                            {-0.047619047619047672, 0.095238095238095233}}};
  const PlaneTriangle m = {{{-0.23809523809523836, -0.047619047619047616},
                            {-0.23809523809523792, 0.2857142857142857},
                            {0.095238095238095344, -0.047619047619047616}}};
  const PlaneTriangle other = {{{-0.23809523809523792, 0.2857142857142857},
                                {0.095238095238095344, 0.2857142857142857},
                                {0.095238095238095344, -0.047619047619047616}}};
  std::vector<PlanePoint> poly;
  auto area = [&] {
    double a2 = 0;
    for (std::size_t k = 0; k < poly.size(); ++k)
      a2 += poly[k][0] * poly[(k + 1) % poly.size()][1] - poly[k][1] * poly[(k + 1) % poly.size()][0];
    return a2 / 2;
  };
  intersect_triangles(s, m, poly);
  const double inside = area();
  intersect_triangles(s, other, poly);
  const double outside = area();
  EXPECT_NEAR(inside, signed_area2(s) / 2, 1e-16);
  EXPECT_NEAR(outside, 0.0, 1e-16);
}

// The clip against CGAL's exact-constructions intersection (the oracle):
// random triangle pairs, and pairs from two grids of 7 and 12 divisions
// rotated by the same inexact angle, whose edges lie on common lines up to
// round-off (the case that CGAL's inexact kernel got wrong).
TEST(TransferGeometry, TriangleIntersectionAgreesWithExactCgal) {
  using K = CGAL::Exact_predicates_exact_constructions_kernel;
  auto exact_area = [](const PlaneTriangle& a, const PlaneTriangle& b) {
    auto tri = [](const PlaneTriangle& t) {
      return K::Triangle_2(K::Point_2(t[0][0], t[0][1]), K::Point_2(t[1][0], t[1][1]), K::Point_2(t[2][0], t[2][1]));
    };
    const auto r = CGAL::intersection(tri(a), tri(b));
    if (!r) return 0.0;
    if (const auto* t = boost::get<K::Triangle_2>(&*r)) return std::fabs(CGAL::to_double(t->area()));
    if (const auto* p = boost::get<std::vector<K::Point_2>>(&*r)) {
      K::FT a2 = 0;
      for (std::size_t k = 0; k < p->size(); ++k) {
        const auto &u = (*p)[k], &v = (*p)[(k + 1) % p->size()];
        a2 += u.x() * v.y() - u.y() * v.x();
      }
      return std::fabs(CGAL::to_double(a2)) / 2;
    }
    return 0.0;  // a point or a segment
  };
  auto clip_area = [](const PlaneTriangle& a, const PlaneTriangle& b) {
    std::vector<PlanePoint> poly;
    intersect_triangles(a, b, poly);
    double a2 = 0;
    for (std::size_t k = 0; k < poly.size(); ++k)
      a2 += poly[k][0] * poly[(k + 1) % poly.size()][1] - poly[k][1] * poly[(k + 1) % poly.size()][0];
    return a2 / 2;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0;
  int overlapping = 0;
  auto check = [&](const PlaneTriangle& a, const PlaneTriangle& b) {
    // Round-off of an area scales with the squared size, not with the area
    // (random triangles may be slivers).
    double size = 0;
    for (const auto* t : {&a, &b})
      for (const auto& p : *t)
        for (const auto& q : *t) size = std::max(size, std::hypot(p[0] - q[0], p[1] - q[1]));
    const double scale = size * size;
    const double e = exact_area(a, b), c = clip_area(a, b);
    overlapping += e > 1e-12 * scale;
    worst = std::max(worst, std::fabs(c - e) / scale);
  };
  for (int i = 0; i < 2000; ++i) {
    PlaneTriangle a, b;
    for (auto* t : {&a, &b})
      for (auto& p : *t) p = {u(rng), u(rng)};
    check(a, b);
  }
  const double c = std::cos(0.47), sn = std::sin(0.47);
  auto grid_triangle = [&](int n, int i, int j, bool upper) {
    auto at = [&](int a, int b) {
      const double x = static_cast<double>(a) / n, y = static_cast<double>(b) / n;
      return PlanePoint{c * x - sn * y, sn * x + c * y};
    };
    return upper ? PlaneTriangle{at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}
                 : PlaneTriangle{at(i, j), at(i + 1, j), at(i, j + 1)};
  };
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j)
      for (int k = 0; k < 12; ++k)
        for (int l = 0; l < 12; ++l)
          for (int ua = 0; ua < 2; ++ua)
            for (int ub = 0; ub < 2; ++ub) check(grid_triangle(7, i, j, ua), grid_triangle(12, k, l, ub));
  std::printf("clip vs exact CGAL: %d overlapping pairs, worst area difference %.2e (relative to the squared size)\n",
              overlapping, worst);
  EXPECT_GT(overlapping, 1000);
  EXPECT_LT(worst, 1e-13);
}

TEST(TransferGeometry, QuadrilateralSplit) {
  std::array<PlaneTriangle, 2> t;
  // Non-convex ("dart") quadrilateral: only the diagonal 1-3 lies inside.
  const std::array<PlanePoint, 4> dart = {{{0, 0}, {2, 1}, {0, 2}, {0.5, 1}}};
  ASSERT_TRUE(split_quadrilateral(dart, t));
  EXPECT_NEAR(signed_area2(t[0]) + signed_area2(t[1]), 2 * 1.5, 1e-14);
  EXPECT_GT(signed_area2(t[0]) * signed_area2(t[1]), 0);
  const std::array<PlanePoint, 4> bowtie = {{{0, 0}, {1, 1}, {1, 0}, {0, 1}}};
  EXPECT_FALSE(split_quadrilateral(bowtie, t));
}

TEST(TransferGeometry, BoxSearchMatchesBruteForce) {
  const Surface a = test::flat_surface(grid::FacetType::tri3, 7, 5, 0, 1, 0, 1, 0.0, true);
  const Surface b = test::flat_surface(grid::FacetType::quad4, 11, 13, 0.05, 1.3, -0.2, 0.9, 0.02, false);
  const double dist = 0.05;
  const auto pairs = candidate_pairs(a, b, dist);
  std::vector<std::array<int, 2>> brute;
  auto box = [](const Surface& s, int f, double g, double* lo, double* hi) {
    for (int j = 0; j < 3; ++j) lo[j] = 1e300, hi[j] = -1e300;
    for (int k = 0; k < s.nodes_per_face(); ++k)
      for (int j = 0; j < 3; ++j) {
        lo[j] = std::min(lo[j], s.x[s.face_node(f, k)][j] - g);
        hi[j] = std::max(hi[j], s.x[s.face_node(f, k)][j] + g);
      }
  };
  for (int i = 0; i < a.n_faces(); ++i)
    for (int j = 0; j < b.n_faces(); ++j) {
      double la[3], ha[3], lb[3], hb[3];
      box(a, i, dist, la, ha);
      box(b, j, 0, lb, hb);
      bool hit = true;
      for (int k = 0; k < 3; ++k) hit = hit && la[k] <= hb[k] && lb[k] <= ha[k];
      if (hit) brute.push_back({i, j});
    }
  EXPECT_EQ(pairs, brute);
  EXPECT_GT(pairs.size(), 0u);
}

TEST(TransferGeometry, DualCoefficientsAreTheClosedForms) {
  for (grid::Shape s : {grid::Shape::line2, grid::Shape::tri3, grid::Shape::quad4}) {
    const int n = grid::shape_nodes(s);
    const auto& rule = grid::quadrature_rule(s, 4);
    LocalMatrix M = LocalMatrix::Zero(n, n), A;
    LocalVector d = LocalVector::Zero(n);
    const double jac = 0.37;  // an affine face: constant area element
    for (std::size_t q = 0; q < rule.points.size(); ++q) {
      double N[4];
      face_shape(s, Vec2(rule.points[q][0], rule.points[q][1]), N);
      for (int a = 0; a < n; ++a) {
        d[a] += jac * rule.weights[q] * N[a];
        for (int b = 0; b < n; ++b) M(a, b) += jac * rule.weights[q] * N[a] * N[b];
      }
    }
    ASSERT_TRUE(dual_coefficients(M, d, A));
    EXPECT_NEAR((A - closed_form_dual_coefficients(s)).cwiseAbs().maxCoeff(), 0, 1e-12) << grid::name(s);
    // Biorthogonality and the partition of unity.
    EXPECT_NEAR((A * M - LocalMatrix(d.asDiagonal())).cwiseAbs().maxCoeff(), 0, 1e-14);
    EXPECT_NEAR((A.colwise().sum() - Eigen::RowVectorXd::Ones(n)).cwiseAbs().maxCoeff(), 0, 1e-13);
  }
  LocalMatrix singular = LocalMatrix::Ones(3, 3), A;
  EXPECT_FALSE(dual_coefficients(singular, LocalVector::Ones(3), A));
}

TEST(TransferGeometry, BoundaryModificationOfLine2) {
  // Wohlmuth: with node 0 on the boundary, the interior multiplier is φ ≡ 1.
  LocalMatrix A = closed_form_dual_coefficients(grid::Shape::line2);
  const char bnd[2] = {1, 0};
  ASSERT_TRUE(remove_boundary_multipliers(A, bnd));
  EXPECT_DOUBLE_EQ(A(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(A(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(A(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(A(1, 1), 1.0);
  const char all[2] = {1, 1};
  EXPECT_FALSE(remove_boundary_multipliers(A, all));
}

TEST(TransferGeometry, SurfaceFromMesh) {
  using grid::CellType;
  for (CellType t : {CellType::tri3, CellType::quad4, CellType::tet4, CellType::hex8}) {
    const int d = grid::cell_dimension(t);
    const grid::Mesh m = test::block_mesh(t, {3, 4, 2}, {0, 0, 0}, {1.5, 2, 1});
    const Surface s = make_surface(m, {d == 2 ? "ymax" : "zmax"});
    validate_surface(s);
    // All faces point up (+y in 2D, +z in 3D); areas add up; boundary nodes.
    double total = 0;
    for (int f = 0; f < s.n_faces(); ++f) {
      const FaceGeometry g = FaceGeometry::of(s, f);
      const Vec3 n = g.normal(g.centre()).normalized();
      EXPECT_NEAR(n[d - 1], 1.0, 1e-14) << grid::name(t) << " face " << f;
      total += face_area(s, f);
    }
    EXPECT_NEAR(total, d == 2 ? 1.5 : 3.0, 1e-13);
    const auto area = node_areas(s);
    double sum = 0;
    for (double a : area) sum += a;
    EXPECT_NEAR(sum, total, 1e-13);
    const auto normals = averaged_normals(s);
    for (const auto& n : normals) EXPECT_NEAR(n[d - 1], 1.0, 1e-14);
    const auto bnd = boundary_nodes(s);
    int nb = 0;
    for (char b : bnd) nb += b;
    EXPECT_EQ(nb, d == 2 ? 2 : 2 * (3 + 4));
  }
  const grid::Mesh m = test::block_mesh(CellType::quad4, {2, 2, 0}, {0, 0, 0}, {1, 1, 0});
  EXPECT_THROW(make_surface(m, {"nonexistent"}), std::runtime_error);
}
