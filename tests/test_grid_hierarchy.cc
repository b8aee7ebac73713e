// Tests of grid/grid_hierarchy: level sizes, prolongation shapes, composed
// prolongations reproduce linear functions, curved boundaries on all levels.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"
#include "grid/mesh_geometry.hh"

using namespace cmg::grid;

namespace {

/// The cube files' DefineConstant N (the other files declare only h: the
/// reader refuses parameters a file does not declare).
std::map<std::string, double> n_parameter(const std::string& file, double n) {
  if (file.rfind("cube", 0) == 0) return {{"N", n}};
  return {};
}
std::string data(const std::string& f) { return std::string(CONTACTMG_DATA_DIR) + "/" + f; }
double linear(const Point& x) { return 0.5 - x[0] + 4.0 * x[1] + 2.0 * x[2]; }
Eigen::VectorXd sample(const Mesh& m) {
  Eigen::VectorXd v(m.n_nodes());
  for (int i = 0; i < m.n_nodes(); ++i) v[i] = linear(m.nodes[i]);
  return v;
}
}  // namespace

TEST(GridHierarchy, LevelsAndProlongations) {
  for (const char* file : {"square.geo", "square_quad.geo", "cube.geo", "cube_hex.geo"}) {
    SCOPED_TRACE(file);
    LoadedMesh lm = load_mesh(data(file), {.parameters = n_parameter(file, 2)});
    const int n_cells0 = lm.mesh.n_cells(), children = lm.mesh.dim == 2 ? 4 : 8;
    GridHierarchy h(lm.mesh, 3, lm.projector.get());
    lm.projector.reset();  // lent only during construction
    ASSERT_EQ(h.n_levels(), 4);
    EXPECT_EQ(&h.finest(), &h.level(3));
    Eigen::VectorXd u = sample(h.level(0));
    for (int l = 1; l < h.n_levels(); ++l) {
      const NodeMatrix& P = h.prolongation(l);
      EXPECT_EQ(P.rows(), h.level(l).n_nodes());
      EXPECT_EQ(P.cols(), h.level(l - 1).n_nodes());
      EXPECT_EQ(h.level(l).n_cells(), n_cells0 * int(std::pow(children, l)));
      EXPECT_NO_THROW(validate_mesh(h.level(l)));
      u = P * u;  // nested interpolation stays exact for linear functions
      EXPECT_LT((u - sample(h.level(l))).lpNorm<Eigen::Infinity>(), 1e-12) << "level " << l;
    }
  }
}

TEST(GridHierarchy, CurvedBoundaryOnEveryLevel) {
  LoadedMesh lm = load_mesh(data("hemisphere.geo"));
  GridHierarchy h(lm.mesh, 2, lm.projector.get());
  const int curved = lm.mesh.boundary_names.at("curved");
  const int flat = lm.mesh.boundary_names.at("flat");
  for (int l = 0; l < h.n_levels(); ++l) {
    const Mesh& m = h.level(l);
    double dev = 0.0, flat_dev = 0.0;
    for (int f = 0; f < m.n_facets(); ++f)
      for (int k = 0; k < 3; ++k) {
        const Point& x = m.nodes[m.facet_node(f, k)];
        if (m.facet_tag[f] == curved) dev = std::max(dev, std::abs(std::hypot(x[0], x[1], x[2] - 1.0) - 1.0));
        if (m.facet_tag[f] == flat) flat_dev = std::max(flat_dev, std::abs(x[2] - 1.0));
      }
    EXPECT_LT(dev, 1e-8) << "level " << l;
    EXPECT_LT(flat_dev, 1e-12) << "level " << l;
    EXPECT_NO_THROW(validate_mesh(m));
  }
}

TEST(GridHierarchy, BadArguments) {
  LoadedMesh lm = load_mesh(data("square.geo"));
  EXPECT_THROW(GridHierarchy(lm.mesh, -1), std::invalid_argument);
  GridHierarchy h(lm.mesh, 0);
  EXPECT_EQ(h.n_levels(), 1);
  EXPECT_THROW(h.prolongation(0), std::out_of_range);
  EXPECT_THROW(h.level(1), std::out_of_range);
}
