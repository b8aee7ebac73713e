// Tests of grid/reference_element: shape functions (nodal, partition of unity,
// gradients by finite differences) and quadrature exactness on monomials.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "grid/reference_element.hh"

using namespace cmg::grid;

namespace {

const Shape all_shapes[] = {Shape::line2, Shape::tri3, Shape::quad4, Shape::tet4, Shape::hex8};

bool is_simplex(Shape s) { return s == Shape::tri3 || s == Shape::tet4; }

double factorial(int n) {
  double f = 1.0;
  for (int k = 2; k <= n; ++k) f *= k;
  return f;
}

// Exact integral of x^a y^b z^c over the reference element.
double exact_monomial(Shape s, int a, int b, int c) {
  const int d = shape_dimension(s);
  if (is_simplex(s)) return factorial(a) * factorial(b) * factorial(c) / factorial(a + b + c + d);
  auto line = [](int p) { return p % 2 ? 0.0 : 2.0 / (p + 1); };
  double v = line(a);
  if (d >= 2) v *= line(b);
  if (d >= 3) v *= line(c);
  return v;
}

std::vector<Point> sample_points(Shape s) {
  if (is_simplex(s)) return {{0.1, 0.2, 0.3}, {0.25, 0.25, 0.25}, {0.6, 0.1, 0.05}};
  return {{0.3, -0.7, 0.2}, {0.0, 0.0, 0.0}, {-0.9, 0.5, -0.4}};
}

}  // namespace

TEST(ReferenceElement, Sizes) {
  EXPECT_EQ(shape_of(CellType::tri3), Shape::tri3);
  EXPECT_EQ(shape_of(CellType::hex8), Shape::hex8);
  EXPECT_EQ(shape_of(FacetType::line2), Shape::line2);
  EXPECT_EQ(shape_of(FacetType::quad4), Shape::quad4);
  const int dims[] = {1, 2, 2, 3, 3}, nodes[] = {2, 3, 4, 4, 8};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(shape_dimension(all_shapes[i]), dims[i]);
    EXPECT_EQ(shape_nodes(all_shapes[i]), nodes[i]);
  }
}

TEST(ReferenceElement, ShapeFunctionsAreNodal) {
  for (Shape s : all_shapes) {
    const int n = shape_nodes(s);
    std::vector<double> N(n);
    for (int k = 0; k < n; ++k) {
      shape_values(s, reference_node(s, k), N.data());
      for (int j = 0; j < n; ++j) EXPECT_NEAR(N[j], j == k ? 1.0 : 0.0, 1e-15) << name(s);
    }
  }
}

TEST(ReferenceElement, PartitionOfUnityAndGradients) {
  for (Shape s : all_shapes) {
    const int n = shape_nodes(s), d = shape_dimension(s);
    std::vector<double> N(n), dN(n * d), Np(n), Nm(n);
    for (const Point& xi : sample_points(s)) {
      shape_values(s, xi, N.data());
      shape_gradients(s, xi, dN.data());
      double sum = 0.0;
      for (double v : N) sum += v;
      EXPECT_NEAR(sum, 1.0, 1e-14) << name(s);
      for (int j = 0; j < d; ++j) {
        double gsum = 0.0;
        for (int k = 0; k < n; ++k) gsum += dN[k * d + j];
        EXPECT_NEAR(gsum, 0.0, 1e-14) << name(s);
        // Central differences are exact for these (multi)linear functions.
        Point p = xi, m = xi;
        p[j] += 1e-3, m[j] -= 1e-3;
        shape_values(s, p, Np.data());
        shape_values(s, m, Nm.data());
        for (int k = 0; k < n; ++k) EXPECT_NEAR(dN[k * d + j], (Np[k] - Nm[k]) / 2e-3, 1e-10) << name(s);
      }
    }
  }
}

TEST(ReferenceElement, QuadratureWeightsSumToVolume) {
  for (Shape s : all_shapes)
    for (int o = 0; o <= max_quadrature_order; ++o) {
      const QuadratureRule& q = quadrature_rule(s, o);
      EXPECT_EQ(q.dim, shape_dimension(s));
      ASSERT_EQ(q.points.size(), q.weights.size());
      double sum = 0.0;
      for (double w : q.weights) {
        EXPECT_GT(w, 0.0);
        sum += w;
      }
      // Summing up to 11^3 rounded weights: allow a few ulps per point.
      EXPECT_NEAR(sum, reference_volume(s), 1e-13) << name(s) << " order " << o;
    }
}

TEST(ReferenceElement, QuadratureIntegratesMonomialsExactly) {
  for (Shape s : all_shapes) {
    const int d = shape_dimension(s);
    for (int o = 0; o <= max_quadrature_order; ++o) {
      const QuadratureRule& q = quadrature_rule(s, o);
      for (const Point& p : q.points) {  // points inside the element
        if (is_simplex(s)) {
          EXPECT_GT(p[0] + p[1] + p[2], 0.0);
          EXPECT_LT(p[0] + p[1] + p[2], 1.0);
        }
        for (int j = 0; j < d; ++j) EXPECT_LT(std::abs(p[j]), 1.0);
      }
      const int cmax = d >= 3 ? o : 0, bmax = d >= 2 ? o : 0;
      for (int a = 0; a <= o; ++a)
        for (int b = 0; b <= bmax; ++b)
          for (int c = 0; c <= cmax; ++c) {
            if (is_simplex(s) && a + b + c > o) continue;
            double v = 0.0;
            for (size_t i = 0; i < q.points.size(); ++i) {
              const Point& p = q.points[i];
              v += q.weights[i] * std::pow(p[0], a) * std::pow(p[1], b) * std::pow(p[2], c);
            }
            EXPECT_NEAR(v, exact_monomial(s, a, b, c), 1e-13)
                << name(s) << " order " << o << " monomial " << a << b << c;
          }
    }
  }
}

TEST(ReferenceElement, QuadratureOrderChecked) {
  EXPECT_THROW(quadrature_rule(Shape::tri3, -1), std::invalid_argument);
  EXPECT_THROW(quadrature_rule(Shape::hex8, max_quadrature_order + 1), std::invalid_argument);
}

TEST(ReferenceElement, LowOrderRulesAreSmall) {
  EXPECT_EQ(quadrature_rule(Shape::tri3, 2).points.size(), 3u);
  EXPECT_EQ(quadrature_rule(Shape::tet4, 2).points.size(), 4u);
  EXPECT_EQ(quadrature_rule(Shape::quad4, 3).points.size(), 4u);
  EXPECT_EQ(quadrature_rule(Shape::hex8, 1).points.size(), 1u);
}
