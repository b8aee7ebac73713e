#include "grid/reference_element.hh"

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cmg::grid {

Shape shape_of(CellType t) {
  switch (t) {
    case CellType::tri3:
      return Shape::tri3;
    case CellType::quad4:
      return Shape::quad4;
    case CellType::tet4:
      return Shape::tet4;
    case CellType::hex8:
      return Shape::hex8;
  }
  throw std::invalid_argument("shape_of: unknown CellType");
}

Shape shape_of(FacetType t) {
  switch (t) {
    case FacetType::line2:
      return Shape::line2;
    case FacetType::tri3:
      return Shape::tri3;
    case FacetType::quad4:
      return Shape::quad4;
  }
  throw std::invalid_argument("shape_of: unknown FacetType");
}

int shape_dimension(Shape s) {
  switch (s) {
    case Shape::line2:
      return 1;
    case Shape::tri3:
    case Shape::quad4:
      return 2;
    case Shape::tet4:
    case Shape::hex8:
      return 3;
  }
  return 0;
}

int shape_nodes(Shape s) {
  switch (s) {
    case Shape::line2:
      return 2;
    case Shape::tri3:
      return 3;
    case Shape::quad4:
    case Shape::tet4:
      return 4;
    case Shape::hex8:
      return 8;
  }
  return 0;
}

const char* name(Shape s) {
  switch (s) {
    case Shape::line2:
      return "line2";
    case Shape::tri3:
      return "tri3";
    case Shape::quad4:
      return "quad4";
    case Shape::tet4:
      return "tet4";
    case Shape::hex8:
      return "hex8";
  }
  return "unknown";
}

double reference_volume(Shape s) {
  switch (s) {
    case Shape::line2:
      return 2.0;
    case Shape::tri3:
      return 0.5;
    case Shape::quad4:
      return 4.0;
    case Shape::tet4:
      return 1.0 / 6.0;
    case Shape::hex8:
      return 8.0;
  }
  return 0.0;
}

namespace {

constexpr std::array<Point, 2> line2_nodes{{{-1, 0, 0}, {1, 0, 0}}};
constexpr std::array<Point, 3> tri3_nodes{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}};
constexpr std::array<Point, 4> quad4_nodes{{{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}};
constexpr std::array<Point, 4> tet4_nodes{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
constexpr std::array<Point, 8> hex8_nodes{
    {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}}};

// Gauss-Jacobi rule for the weight (1-x)^alpha on [-1,1] (Golub & Welsch 1969):
// the nodes are the eigenvalues of the Jacobi matrix of the recurrence below.
// beta = 0 throughout; alpha = 0 is Gauss-Legendre.
struct Rule1d {
  std::vector<double> x, w;
};

// Monic three-term recurrence of the Jacobi polynomials (beta = 0):
// pi_{k+1} = (x - a_k) pi_k - b_k pi_{k-1}.
double jacobi_a(int k, double alpha) {
  const double s = 2.0 * k + alpha;
  return k == 0 ? -alpha / (alpha + 2.0) : -alpha * alpha / (s * (s + 2.0));
}
double jacobi_b(int k, double alpha) {
  const double s = 2.0 * k + alpha;
  return 4.0 * k * (k + alpha) * k * (k + alpha) / (s * s * (s + 1.0) * (s - 1.0));
}

Rule1d gauss_jacobi(int n, double alpha) {
  // mu0 = int_{-1}^{1} (1-x)^alpha dx.
  const double mu0 = std::pow(2.0, alpha + 1.0) / (alpha + 1.0);
  Rule1d r;
  if (n == 1) {
    r.x = {jacobi_a(0, alpha)};
    r.w = {mu0};
    return r;
  }
  Eigen::VectorXd diag(n), sub(n - 1);
  for (int k = 0; k < n; ++k) diag[k] = jacobi_a(k, alpha);
  for (int k = 1; k < n; ++k) sub[k - 1] = std::sqrt(jacobi_b(k, alpha));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
  es.computeFromTridiagonal(diag, sub, Eigen::EigenvaluesOnly);
  // Polish each eigenvalue by Newton on the orthonormal p_n and take the
  // Christoffel weight 1 / sum_{k<n} p_k(x)^2: this is accurate to round-off,
  // whereas eigenvector-based weights lose a few digits.
  for (int i = 0; i < n; ++i) {
    double x = es.eigenvalues()[i], sum = 0.0;
    for (int it = 0; it < 3; ++it) {
      double pm = 0.0, p = 1.0 / std::sqrt(mu0), dpm = 0.0, dp = 0.0;
      sum = p * p;
      for (int k = 0; k < n; ++k) {
        const double sb = k > 0 ? std::sqrt(jacobi_b(k, alpha)) : 0.0;
        const double sb1 = std::sqrt(jacobi_b(k + 1, alpha));
        const double pn = ((x - jacobi_a(k, alpha)) * p - sb * pm) / sb1;
        const double dpn = (p + (x - jacobi_a(k, alpha)) * dp - sb * dpm) / sb1;
        pm = p, p = pn, dpm = dp, dp = dpn;
        if (k + 1 < n) sum += p * p;
      }
      x -= p / dp;
    }
    r.x.push_back(x);
    r.w.push_back(1.0 / sum);
  }
  // Make the symmetric Legendre rule exactly symmetric (round-off hygiene).
  if (alpha == 0.0) {
    for (int k = 0; k < n / 2; ++k) {
      const double x = 0.5 * (r.x[n - 1 - k] - r.x[k]);
      const double w = 0.5 * (r.w[n - 1 - k] + r.w[k]);
      r.x[k] = -x, r.x[n - 1 - k] = x;
      r.w[k] = w, r.w[n - 1 - k] = w;
    }
    if (n % 2 == 1) r.x[n / 2] = 0.0;
  }
  return r;
}

int points_for_order(int order) { return order / 2 + 1; }  // 2n-1 >= order

QuadratureRule tensor_rule(int dim, int order) {
  const Rule1d g = gauss_jacobi(points_for_order(order), 0.0);
  const int n = static_cast<int>(g.x.size());
  QuadratureRule q;
  q.dim = dim;
  const int nk = dim >= 3 ? n : 1, nj = dim >= 2 ? n : 1;
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < n; ++i) {
        Point p{g.x[i], dim >= 2 ? g.x[j] : 0.0, dim >= 3 ? g.x[k] : 0.0};
        q.points.push_back(p);
        q.weights.push_back(g.w[i] * (dim >= 2 ? g.w[j] : 1.0) * (dim >= 3 ? g.w[k] : 1.0));
      }
  return q;
}

// Collapsed coordinates: x = (1+u)(1-v)/4, y = (1+v)/2 with Jacobian (1-v)/8,
// absorbed into a Gauss-Jacobi alpha=1 rule in v. A monomial of total degree p
// has degree <= p in u and in v, so n = p/2+1 points per direction suffice.
QuadratureRule triangle_rule(int order) {
  QuadratureRule q;
  q.dim = 2;
  if (order <= 1) {
    q.points = {{1.0 / 3.0, 1.0 / 3.0, 0.0}};
    q.weights = {0.5};
    return q;
  }
  if (order == 2) {  // Strang & Fix: the three interior points, degree 2.
    q.points = {{1.0 / 6.0, 1.0 / 6.0, 0.0}, {2.0 / 3.0, 1.0 / 6.0, 0.0}, {1.0 / 6.0, 2.0 / 3.0, 0.0}};
    q.weights = {1.0 / 6.0, 1.0 / 6.0, 1.0 / 6.0};
    return q;
  }
  const int n = points_for_order(order);
  const Rule1d gu = gauss_jacobi(n, 0.0), gv = gauss_jacobi(n, 1.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double u = gu.x[i], v = gv.x[j];
      q.points.push_back({(1.0 + u) * (1.0 - v) / 4.0, (1.0 + v) / 2.0, 0.0});
      q.weights.push_back(gu.w[i] * gv.w[j] / 8.0);
    }
  return q;
}

// x = (1+u)(1-v)(1-w)/8, y = (1+v)(1-w)/4, z = (1+w)/2, Jacobian
// (1-v)(1-w)^2/64: Gauss-Jacobi alpha=1 in v and alpha=2 in w.
QuadratureRule tetrahedron_rule(int order) {
  QuadratureRule q;
  q.dim = 3;
  if (order <= 1) {
    q.points = {{0.25, 0.25, 0.25}};
    q.weights = {1.0 / 6.0};
    return q;
  }
  if (order == 2) {  // Keast's 4-point degree-2 rule.
    const double a = 0.5854101966249685, b = 0.1381966011250105;
    q.points = {{b, b, b}, {a, b, b}, {b, a, b}, {b, b, a}};
    q.weights = {1.0 / 24.0, 1.0 / 24.0, 1.0 / 24.0, 1.0 / 24.0};
    return q;
  }
  const int n = points_for_order(order);
  const Rule1d gu = gauss_jacobi(n, 0.0), gv = gauss_jacobi(n, 1.0), gw = gauss_jacobi(n, 2.0);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double u = gu.x[i], v = gv.x[j], w = gw.x[k];
        q.points.push_back({(1.0 + u) * (1.0 - v) * (1.0 - w) / 8.0, (1.0 + v) * (1.0 - w) / 4.0, (1.0 + w) / 2.0});
        q.weights.push_back(gu.w[i] * gv.w[j] * gw.w[k] / 64.0);
      }
  return q;
}

constexpr int n_shapes = 5;

struct RuleTable {
  std::array<std::vector<QuadratureRule>, n_shapes> rules;
  RuleTable() {
    for (int o = 0; o <= max_quadrature_order; ++o) {
      rules[int(Shape::line2)].push_back(tensor_rule(1, o));
      rules[int(Shape::quad4)].push_back(tensor_rule(2, o));
      rules[int(Shape::hex8)].push_back(tensor_rule(3, o));
      rules[int(Shape::tri3)].push_back(triangle_rule(o));
      rules[int(Shape::tet4)].push_back(tetrahedron_rule(o));
    }
  }
};

}  // namespace

const Point& reference_node(Shape s, int k) {
  if (k < 0 || k >= shape_nodes(s))
    throw std::out_of_range(std::string("reference_node: index out of range for ") + name(s));
  switch (s) {
    case Shape::line2:
      return line2_nodes[k];
    case Shape::tri3:
      return tri3_nodes[k];
    case Shape::quad4:
      return quad4_nodes[k];
    case Shape::tet4:
      return tet4_nodes[k];
    case Shape::hex8:
      return hex8_nodes[k];
  }
  return line2_nodes[0];
}

const QuadratureRule& quadrature_rule(Shape s, int order) {
  static const RuleTable table;  // built once, thread-safe (magic static)
  if (order < 0 || order > max_quadrature_order)
    throw std::invalid_argument("quadrature_rule: order " + std::to_string(order) + " outside 0.." +
                                std::to_string(max_quadrature_order));
  return table.rules[static_cast<int>(s)][order];
}

void shape_values(Shape s, const Point& xi, double* N) {
  const double x = xi[0], y = xi[1], z = xi[2];
  switch (s) {
    case Shape::line2:
      N[0] = 0.5 * (1.0 - x);
      N[1] = 0.5 * (1.0 + x);
      return;
    case Shape::tri3:
      N[0] = 1.0 - x - y;
      N[1] = x;
      N[2] = y;
      return;
    case Shape::tet4:
      N[0] = 1.0 - x - y - z;
      N[1] = x;
      N[2] = y;
      N[3] = z;
      return;
    case Shape::quad4:
      for (int k = 0; k < 4; ++k) {
        const Point& p = quad4_nodes[k];
        N[k] = 0.25 * (1.0 + p[0] * x) * (1.0 + p[1] * y);
      }
      return;
    case Shape::hex8:
      for (int k = 0; k < 8; ++k) {
        const Point& p = hex8_nodes[k];
        N[k] = 0.125 * (1.0 + p[0] * x) * (1.0 + p[1] * y) * (1.0 + p[2] * z);
      }
      return;
  }
}

void shape_gradients(Shape s, const Point& xi, double* dN) {
  const double x = xi[0], y = xi[1], z = xi[2];
  switch (s) {
    case Shape::line2:
      dN[0] = -0.5;
      dN[1] = 0.5;
      return;
    case Shape::tri3:
      dN[0] = -1.0, dN[1] = -1.0;
      dN[2] = 1.0, dN[3] = 0.0;
      dN[4] = 0.0, dN[5] = 1.0;
      return;
    case Shape::tet4:
      for (int k = 0; k < 12; ++k) dN[k] = 0.0;
      dN[0] = dN[1] = dN[2] = -1.0;
      dN[3 + 0] = 1.0;
      dN[6 + 1] = 1.0;
      dN[9 + 2] = 1.0;
      return;
    case Shape::quad4:
      for (int k = 0; k < 4; ++k) {
        const Point& p = quad4_nodes[k];
        dN[2 * k + 0] = 0.25 * p[0] * (1.0 + p[1] * y);
        dN[2 * k + 1] = 0.25 * (1.0 + p[0] * x) * p[1];
      }
      return;
    case Shape::hex8:
      for (int k = 0; k < 8; ++k) {
        const Point& p = hex8_nodes[k];
        const double fx = 1.0 + p[0] * x, fy = 1.0 + p[1] * y, fz = 1.0 + p[2] * z;
        dN[3 * k + 0] = 0.125 * p[0] * fy * fz;
        dN[3 * k + 1] = 0.125 * fx * p[1] * fz;
        dN[3 * k + 2] = 0.125 * fx * fy * p[2];
      }
      return;
  }
}

}  // namespace cmg::grid
