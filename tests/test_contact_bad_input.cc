// contact/: input errors throw std::runtime_error whose message names the
// offending thing (material, value, boundary, material id, expression), so
// that apps/ only has to add the parameter file name.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "contact/assembly.hh"
#include "contact/expression.hh"
#include "contact/material.hh"
#include "contact/rigid_modes.hh"
#include "test_contact_meshes.hh"

namespace cmg::contact {
namespace {

using grid::CellType;
using Kind = BoundaryCondition::Kind;

// Runs f, expects std::runtime_error, returns its message.
template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error thrown";
  return {};
}

#define EXPECT_CONTAINS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

const std::vector<BoundaryCondition> clamp_left = {
    {"left", Kind::dirichlet, {Expression(0.0), Expression(0.0), Expression(0.0)}}};

std::vector<BoundaryCondition> clamp(int d) {
  auto b = clamp_left;
  if (d == 2) b[0].value[2].reset();
  return b;
}

TEST(ContactBadInput, PoissonRatioHalfOrMore) {
  for (double nu : {0.5, 0.7}) {
    const std::string msg = message_of([&] { LinearElasticMaterial{1.0, nu}.validate("rubber"); });
    EXPECT_CONTAINS(msg, "rubber");
    EXPECT_CONTAINS(msg, "Poisson");
    EXPECT_CONTAINS(msg, std::to_string(nu).substr(0, 3));
  }
  const std::string msg = message_of([] { LinearElasticMaterial{1.0, -1.0}.validate("foam"); });
  EXPECT_CONTAINS(msg, "foam");
  EXPECT_CONTAINS(msg, "-1");
}

TEST(ContactBadInput, NegativeYoungsModulusNamesMaterial) {
  const std::string msg = message_of([] { LinearElasticMaterial{-3.0, 0.3}.validate("steel"); });
  EXPECT_CONTAINS(msg, "steel");
  EXPECT_CONTAINS(msg, "Young");
  EXPECT_CONTAINS(msg, "-3");
  // Through assembly the material is named by the mesh's physical name.
  const grid::Mesh m = test::structured_mesh(CellType::tri3, 2);
  const std::string msg2 = message_of([&] { assemble_elasticity(m, {{1, {0.0, 0.3}}}, {}, clamp(2)); });
  EXPECT_CONTAINS(msg2, "body");
  EXPECT_CONTAINS(msg2, "Young");
}

TEST(ContactBadInput, UnknownBoundaryName) {
  const grid::Mesh m = test::structured_mesh(CellType::quad4, 2);
  const std::vector<BoundaryCondition> bcs = {
      {"lefft", Kind::dirichlet, {Expression(0.0), Expression(0.0), std::nullopt}}};
  const std::string msg = message_of([&] { assemble_elasticity(m, {{1, {1.0, 0.3}}}, {}, bcs); });
  EXPECT_CONTAINS(msg, "\"lefft\"");
  EXPECT_CONTAINS(msg, "left");  // lists what the mesh has
  const std::vector<BoundaryCondition> neumann = {
      {"nowhere", Kind::neumann, {Expression(1.0), std::nullopt, std::nullopt}}};
  EXPECT_CONTAINS(message_of([&] { assemble_laplace(m, {{1, 1.0}}, 0.0, neumann); }), "nowhere");
}

TEST(ContactBadInput, MissingMaterialId) {
  grid::Mesh m = test::structured_mesh(CellType::tet4, 2);
  m.cell_material[5] = 42;
  const std::string msg = message_of([&] { assemble_elasticity(m, {{1, {1.0, 0.3}}}, {}, clamp(3)); });
  EXPECT_CONTAINS(msg, "42");
  const std::string msg2 = message_of([&] { assemble_laplace(m, {{1, 1.0}}, 0.0, {}); });
  EXPECT_CONTAINS(msg2, "42");
  // With a physical name the name is given as well.
  m.material_names["insert"] = 42;
  EXPECT_CONTAINS(message_of([&] { assemble_laplace(m, {{1, 1.0}}, 0.0, {}); }), "insert");
}

TEST(ContactBadInput, ComponentBeyondDimension) {
  const grid::Mesh m = test::structured_mesh(CellType::tri3, 2);
  const std::string msg = message_of([&] { assemble_elasticity(m, {{1, {1.0, 0.3}}}, {}, clamp_left); });
  EXPECT_CONTAINS(msg, "left");
  EXPECT_CONTAINS(msg, "component z");
}

TEST(ContactBadInput, FloatingProblem) {
  for (CellType t : {CellType::quad4, CellType::tet4}) {
    const grid::Mesh m = test::structured_mesh(t, 3);
    const int d = m.dim;
    const std::string of = " of " + std::to_string(d == 2 ? 3 : 6) + " fixed";
    // No Dirichlet data at all.
    const LinearSystem none = assemble_elasticity(m, {{1, {1.0, 0.3}}}, {}, {});
    std::string msg = message_of([&] { check_rigid_modes_fixed(m, none.fixed, d); });
    EXPECT_CONTAINS(msg, "floating");
    EXPECT_CONTAINS(msg, "(0" + of);
    // Only the x component fixed on one side: y, z translations (and some
    // rotations) stay free.
    const std::vector<BoundaryCondition> only_x = {
        {"left", Kind::dirichlet, {Expression(0.0), std::nullopt, std::nullopt}}};
    const LinearSystem sx = assemble_elasticity(m, {{1, {1.0, 0.3}}}, {}, only_x);
    msg = message_of([&] { check_rigid_modes_fixed(m, sx.fixed, d); });
    EXPECT_CONTAINS(msg, "floating");
    EXPECT_CONTAINS(msg, (d == 2 ? "(2" : "(3") + of);
    // Clamped: fine.
    const LinearSystem ok = assemble_elasticity(m, {{1, {1.0, 0.3}}}, {}, clamp(d));
    EXPECT_NO_THROW(check_rigid_modes_fixed(m, ok.fixed, d));
  }
  // Scalar: a pure Neumann Laplace problem floats by a constant.
  const grid::Mesh m = test::structured_mesh(CellType::tri3, 3);
  const LinearSystem lap = assemble_laplace(m, {{1, 1.0}}, 1.0, {});
  EXPECT_CONTAINS(message_of([&] { check_rigid_modes_fixed(m, lap.fixed, 1); }), "(0 of 1 fixed)");
}

TEST(ContactBadInput, ExpressionParseErrorNamesText) {
  const std::string msg = message_of([] { Expression("sin(x) + foo*y"); });
  EXPECT_CONTAINS(msg, "sin(x) + foo*y");
  EXPECT_CONTAINS(msg, "foo");  // muParser's message points at the token
  EXPECT_CONTAINS(message_of([] { Expression("(1 + x"); }), "(1 + x");
  EXPECT_CONTAINS(message_of([] { VectorExpression({"x", "y", "z", "t"}); }), "at most 3");
}

TEST(ContactBadInput, DegenerateCellNamed) {
  grid::Mesh m = test::structured_mesh(CellType::tri3, 2);
  m.cells[3 * 5 + 2] = m.cells[3 * 5 + 1];  // cell 5 collapses to a segment
  EXPECT_CONTAINS(message_of([&] { assemble_laplace(m, {{1, 1.0}}, 0.0, {}); }), "cell 5");
}

TEST(ContactBadInput, NonPositiveConductivity) {
  const grid::Mesh m = test::structured_mesh(CellType::quad4, 2);
  const std::string msg = message_of([&] { assemble_laplace(m, {{1, 0.0}}, 0.0, {}); });
  EXPECT_CONTAINS(msg, "conductivity");
  EXPECT_CONTAINS(msg, "body");
}

}  // namespace
}  // namespace cmg::contact
