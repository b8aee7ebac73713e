#include "apps/run_config.hh"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <variant>

#include "contact/contact_problem.hh"
#include "grid/refinement.hh"
#include "solver/box_solver.hh"

namespace cmg::apps {

contact::Expression to_expression(const ScalarInput& in) {
  if (auto* d = std::get_if<double>(&in)) return contact::Expression(*d);
  return contact::Expression(std::get<std::string>(in));
}

namespace {

namespace fs = std::filesystem;

// Each section's keys are declared in a table just above the function that
// reads the section; ParameterSection takes defaults, ranges and choices from
// there, so what `contactmg help` shows is what the reader uses.

std::vector<KeyDecl> problem_keys() {
  return {string_key("problem.type", "elasticity",
                     "linear elasticity, scalar Laplace, elastic bodies in contact (a rigid [obstacle] and/or "
                     "[[contact.pair]]) or the scalar obstacle problem",
                     {"elasticity", "laplace", "signorini", "obstacle"})};
}

void read_problem(ParameterSection& top, RunConfig& c) {
  auto s = top.section("problem");
  c.problem_defaulted = !s.has("type");
  c.problem = s.string("type");
  s.check_all_used();
}

std::vector<KeyDecl> mesh_keys() {
  return {
      file_key("mesh.file",
               "the gmsh mesh (.geo, meshed by gmsh, or .msh), relative to the parameter file; "
               "not with [[body]] entries"),
      number_key("mesh.size", 0.0, "gmsh's characteristic mesh length (0: as in the .geo file)", at_least(0)),
      integer_key("mesh.levels", 0, "uniform refinements of the gmsh mesh (the hierarchy has levels + 1 levels)",
                  closed_interval(0, 12)),
      string_key("mesh.tet_refinement", grid::name(grid::TetRefinement{}),
                 "how a tetrahedron is split into 8 (grid/refinement.hh)", {"bey", "shortest-diagonal"}),
      string_key("mesh.node_ordering", grid::name(grid::NodeOrdering{}),
                 "how the refined levels' nodes are numbered (grid/node_ordering.hh): breadth-first for memory "
                 "locality, or as refinement makes them",
                 {"breadth-first", "refinement"}),
      number_key("mesh.parameters.NAME", std::nullopt, "the value of the .geo file's DefineConstant NAME"),
      string_key("body.N.name", std::nullopt, "the body's name: its physical names become \"name/physical\""),
      file_key("body.N.file", "the body's gmsh mesh (.geo or .msh), relative to the parameter file"),
      number_key("body.N.size", std::nullopt, "gmsh's characteristic length of this body (0: as in its .geo file)",
                 at_least(0))
          .note("default: [mesh] size"),
      number_key("body.N.parameters.NAME", std::nullopt, "the value of this body's .geo DefineConstant NAME"),
      string_key("body.N.material", "",
                 "a [materials.NAME] for all cells of this body (empty: by the volumes' "
                 "physical names)"),
  };
}

std::map<std::string, double> read_geo_parameters(ParameterSection& s) {
  std::map<std::string, double> out;
  if (auto g = s.optional_section("parameters")) {
    for (const std::string& k : g->keys()) out[k] = g->number(k);
    g->check_all_used();
  }
  return out;
}

void read_mesh(ParameterSection& top, RunConfig& c) {
  auto bodies = top.table_array("body");
  if (!top.has("mesh") && bodies.empty()) top.fail("mesh", "give [mesh] file = \"...\" or one [[body]] entry per body");
  // With [[body]] entries [mesh] is optional, its sizes and levels still apply.
  auto s = top.section_or_empty("mesh");
  if (bodies.empty()) {
    c.mesh_file = s.file_path("file");
  } else if (s.has("file") || s.has("parameters")) {
    s.fail(s.has("file") ? "file" : "parameters", "with [[body]] entries, each body gives its own file and parameters");
  }
  c.mesh_size = s.number("size");
  c.levels = static_cast<int>(s.integer("levels"));
  c.tet_refinement = s.string("tet_refinement");
  c.node_ordering = s.string("node_ordering");
  c.geo_parameters = read_geo_parameters(s);
  s.check_all_used();
  std::set<std::string> names;
  for (auto& b : bodies) {
    BodyInput in;
    in.name = b.string("name");
    if (in.name.empty() || in.name.find('/') != std::string::npos)
      b.fail("name", "must be non-empty and without '/' (it separates body and physical names)");
    if (!names.insert(in.name).second) b.fail("name", fmt::format("a second body named '{}'", in.name));
    in.file = b.file_path("file");
    in.mesh_size = b.number("size", c.mesh_size);
    in.parameters = read_geo_parameters(b);
    in.material = b.string("material");
    in.where = b.path();
    b.check_all_used();
    c.mesh_file += (c.bodies.empty() ? "" : " + ") + in.file;
    c.bodies.push_back(std::move(in));
  }
}

std::vector<KeyDecl> material_keys() {
  return {
      number_key("materials.NAME.young", std::nullopt,
                 "Young's modulus of the volumes named NAME (\"default\": all others); elasticity, signorini",
                 above(0)),
      number_key("materials.NAME.poisson", std::nullopt, "Poisson's ratio; elasticity, signorini",
                 open_interval(-1, 0.5)),
      number_key("materials.NAME.conductivity", 1.0, "the conductivity; laplace, obstacle", above(0)),
      string_key("materials.NAME.model", "linear",
                 "elasticity, signorini: small-strain linear, or at large deformation St. Venant-Kirchhoff or "
                 "compressible neo-Hooke (then the run is a load-stepped outer trust-region loop; E and poisson "
                 "give the Lame constants)",
                 {"linear", "svk", "neo-hooke"}),
  };
}

void read_materials(ParameterSection& top, RunConfig& c) {
  auto mats = top.section("materials");
  const bool elastic = c.problem == "elasticity" || c.problem == "signorini";
  for (const std::string& name : mats.keys()) {
    auto m = mats.section(name);
    MaterialInput in;
    in.name = name;
    if (elastic) {
      in.young = m.number("young");
      in.poisson = m.number("poisson");
      in.model = m.string("model");
    } else {
      in.conductivity = m.number("conductivity");
    }
    m.check_all_used();
    c.materials.push_back(in);
  }
  mats.check_all_used();
  if (c.materials.empty()) mats.fail("materials", "no material given");
  for (const BodyInput& b : c.bodies) {
    if (b.material.empty()) continue;
    bool found = false;
    for (const auto& m : c.materials) found = found || m.name == b.material;
    if (!found)
      throw InputError(fmt::format("{}: [{}]: material '{}' of body '{}' has no [materials.{}]", c.file, b.where,
                                   b.material, b.name, b.material));
  }
}

std::vector<KeyDecl> boundary_keys() {
  std::vector<KeyDecl> keys{
      string_key("boundary.N.name", std::nullopt,
                 "a physical name of the mesh's boundary (\"body/name\" with [[body]])"),
      string_key("boundary.N.type", std::nullopt, "the kind of boundary condition", {"dirichlet", "neumann"}),
  };
  for (const char* k : {"x", "y", "z"})
    keys.push_back(scalar_key(fmt::format("boundary.N.{}", k), std::nullopt,
                              fmt::format("dirichlet: the {} displacement (a number or an expression in x, y, z); "
                                          "elasticity, signorini (at least one of x, y, z)",
                                          k))
                       .note("absent: free"));
  keys.push_back(array_key("boundary.N.path", 4 * 64, std::nullopt,
                           "dirichlet, instead of x, y, z: the boundary moves rigidly along a piecewise-linear path "
                           "of its translation, knots of four numbers (load t, dx, dy, dz; t increasing, the last "
                           "at 1), every component fixed; large deformation follows it with the load, linear "
                           "problems take t = 1")
                     .note("absent: no translation"));
  keys.push_back(number_key("boundary.N.rotation_angle", std::nullopt,
                            "dirichlet, instead of x, y, z: the boundary rotates rigidly by this angle at full load "
                            "(degrees, growing with the load) about rotation_axis through rotation_centre, before "
                            "the path's translation",
                            closed_interval(-36000, 36000))
                     .note("absent: no rotation"));
  keys.push_back(array_key("boundary.N.rotation_axis", 3, std::vector<ScalarInput>{0.0, 0.0, 1.0},
                           "with rotation_angle: the axis (numbers)"));
  keys.push_back(array_key("boundary.N.rotation_centre", 3, std::vector<ScalarInput>{0.0, 0.0, 0.0},
                           "with rotation_angle: a point of the axis (numbers)"));
  keys.push_back(scalar_key("boundary.N.value", 0.0, "dirichlet: the prescribed value; laplace, obstacle"));
  keys.push_back(array_key("boundary.N.traction", 3, std::nullopt,
                           "neumann: the surface traction vector (numbers or expressions); elasticity, signorini"));
  keys.push_back(scalar_key("boundary.N.flux", std::nullopt, "neumann: the prescribed flux; laplace, obstacle"));
  return keys;
}

/// Up to three finite numbers of `key`, padded with zeros.
std::vector<double> numbers3(ParameterSection& s, const char* key) {
  std::vector<double> v;
  for (auto& e : s.scalar_array(key)) {
    if (!std::holds_alternative<double>(e)) s.fail(key, "expected numbers");
    if (!std::isfinite(std::get<double>(e))) s.fail(key, "expected finite numbers");
    v.push_back(std::get<double>(e));
  }
  while (v.size() < 3) v.push_back(0.0);
  return v;
}

/// Knots of four numbers (t, dx, dy, dz) of `key`, checked (RigidMotion::check_path).
std::vector<std::array<double, 4>> read_path(ParameterSection& s, const char* key) {
  std::vector<double> numbers;
  for (auto& e : s.scalar_array(key)) {
    if (!std::holds_alternative<double>(e)) s.fail(key, "expected numbers");
    numbers.push_back(std::get<double>(e));
  }
  if (numbers.size() % 4 != 0)
    s.fail(key, fmt::format("{} numbers: expected knots of four (t, dx, dy, dz)", numbers.size()));
  contact::RigidMotion motion;
  for (std::size_t k = 0; k < numbers.size(); k += 4)
    motion.path.push_back({numbers[k], numbers[k + 1], numbers[k + 2], numbers[k + 3]});
  try {
    motion.check_path();
  } catch (const std::invalid_argument& e) {
    s.fail(key, e.what());
  }
  return motion.path;
}

/// A boundary's rigid motion: path, rotation_angle (degrees), rotation_axis, rotation_centre.
contact::RigidMotion read_motion(ParameterSection& b) {
  contact::RigidMotion motion;
  if (b.has("path")) motion.path = read_path(b, "path");
  if (b.has("rotation_angle")) {
    motion.angle = b.number("rotation_angle") * M_PI / 180.0;
    const auto axis = numbers3(b, "rotation_axis");
    const auto centre = numbers3(b, "rotation_centre");
    if (axis == std::vector<double>{0.0, 0.0, 0.0})
      b.fail("rotation_axis", "the rotation axis must be a non-zero vector");
    motion.axis = {axis[0], axis[1], axis[2]};
    motion.centre = {centre[0], centre[1], centre[2]};
  }
  return motion;
}

void read_boundaries(ParameterSection& top, RunConfig& c) {
  const bool scalar = c.problem == "laplace" || c.problem == "obstacle";
  for (auto& b : top.table_array("boundary")) {
    BoundaryInput in;
    in.name = b.string("name");
    in.type = b.string("type");
    in.where = b.path();
    if (in.type == "dirichlet" && scalar) {
      in.components.push_back(b.scalar("value"));
    } else if (in.type == "dirichlet") {
      for (const char* k : {"x", "y", "z"})
        in.components.push_back(b.has(k) ? std::optional<ScalarInput>(b.scalar(k)) : std::nullopt);
      bool any = false;
      for (auto& comp : in.components) any = any || comp.has_value();
      if (b.has("path") || b.has("rotation_angle")) {
        if (any)
          b.fail(b.has("path") ? "path" : "rotation_angle",
                 "give either the displacement components x, y, z or a rigid motion (path, rotation_angle), not "
                 "both");
        in.motion = read_motion(b);
        in.components.assign(3, std::nullopt);
      } else if (!any) {
        b.fail("x", "a dirichlet boundary needs at least one of x, y, z (or a rigid motion: path, rotation_angle)");
      }
    } else if (scalar) {
      in.components.push_back(b.scalar("flux"));
    } else {
      for (auto& v : b.scalar_array("traction")) in.components.push_back(v);
    }
    b.check_all_used();
    // A second entry of one kind for the same boundary would silently win
    // over the first (or be ignored): refuse it, naming both entries.
    for (const BoundaryInput& other : c.boundaries)
      if (other.name == in.name && other.type == in.type)
        b.fail("name", fmt::format("a second {} entry for the boundary '{}' (the first is [{}]): give all its "
                                   "components in one entry",
                                   in.type, in.name, other.where));
    // Neumann data on a component the Dirichlet data of the same boundary fix
    // act on fixed dofs only: they would be ignored without a word.
    for (const BoundaryInput& other : c.boundaries) {
      if (other.name != in.name) continue;
      const BoundaryInput& dir = in.type == "dirichlet" ? in : other;
      const BoundaryInput& neu = in.type == "dirichlet" ? other : in;
      for (std::size_t k = 0; k < neu.components.size() && k < dir.components.size(); ++k) {
        const auto* zero = neu.components[k] ? std::get_if<double>(&*neu.components[k]) : nullptr;
        if ((!dir.components[k] && !dir.motion) || !neu.components[k] || (zero && *zero == 0.0)) continue;
        b.fail("type", fmt::format("the neumann data of '{}' ({}) act on what its dirichlet data fix ({}){}: they "
                                   "would be ignored; drop one of them",
                                   in.name, neu.where, dir.where,
                                   scalar ? std::string() : fmt::format(" in component {}", "xyz"[k])));
      }
    }
    c.boundaries.push_back(in);
  }
}

std::vector<KeyDecl> load_keys() {
  return {
      array_key("load.body_force", 3, std::vector<ScalarInput>{0.0},
                "the body force per volume (numbers or expressions; missing components: 0); elasticity, signorini"),
      scalar_key("load.source", 0.0, "the source f of -div(k grad u) = f; laplace, obstacle"),
      integer_key("load.steps", 10,
                  "large deformation (a material model other than linear): equal increments of the load "
                  "(Dirichlet values, loads, obstacle translation); a failed one is halved and retried",
                  closed_interval(1, 100000)),
      boolean_key("load.predictor", true,
                  "large deformation: start each load step from the secant extrapolation of the last two converged "
                  "states (else from the last one)"),
  };
}

void read_load(ParameterSection& top, RunConfig& c) {
  auto s = top.section_or_empty("load");
  if (c.problem == "elasticity" || c.problem == "signorini") {
    c.body_force = s.scalar_array("body_force");
    c.load_steps = static_cast<int>(s.integer("steps"));
    c.load_predictor = s.boolean("predictor");
  } else {
    c.source = s.scalar("source");
  }
  s.check_all_used();
}

std::vector<KeyDecl> contact_keys() {
  return {
      array_key("contact.boundaries", 64, std::nullopt, "the boundaries that may touch the rigid [obstacle] (names)")
          .of_names(),
      number_key("contact.search_distance", 1e300,
                 "only nodes of those boundaries within this distance of the obstacle are constrained", above(0)),
      string_key("contact.pair.N.slave", std::nullopt,
                 "the slave boundary of two bodies in contact (the finer side: it carries the constraints)"),
      string_key("contact.pair.N.master", std::nullopt, "the master boundary"),
      string_key("contact.pair.N.type", "contact", "non-penetration, or tied (glued)", {"contact", "glued"}),
      string_key("contact.pair.N.basis", "dual",
                 "the mortar multiplier basis; standard (Lagrange) for glued only: D_SS^-1 couples the whole "
                 "interface densely",
                 {"dual", "standard"}),
      string_key("contact.pair.N.crosspoints", "keep",
                 "remove: Wohlmuth's modification of the multipliers at the ends of the slave surface",
                 {"keep", "remove"}),
      number_key("contact.pair.N.search_distance", 0.0,
                 "how far along the slave normals the contact search looks (0: the largest slave face diameter)",
                 at_least(0)),
  };
}

std::vector<KeyDecl> obstacle_keys() {
  return {
      string_key("obstacle.type", std::nullopt,
                 "signorini: the rigid obstacle (stl, surface: the solid inside a closed triangulated surface given "
                 "as an .stl file or as a gmsh surface mesh; level-set: a sampled signed distance in a "
                 "contactmg-level-set file)",
                 {"plane", "sphere", "cylinder", "distance", "stl", "surface", "level-set"}),
      file_key("obstacle.file",
               "stl: the .stl file (ASCII or binary; closed, manifold, not self-intersecting); surface: a gmsh "
               ".msh or .geo whose 3-node triangles form such a surface; level-set: the contactmg-level-set file "
               "(contact/level_set_grid.hh); relative to the parameter file"),
      array_key("obstacle.grid_cells", 3, std::nullopt,
                "sample the obstacle's signed distance on a Cartesian grid of this many cells per direction "
                "(trilinear interpolation; 2D: [nx, ny, 0]) between grid_lower and grid_upper, for speed (integers)"),
      array_key("obstacle.grid_lower", 3, std::nullopt, "with grid_cells: the grid's lower corner (numbers)"),
      array_key("obstacle.grid_upper", 3, std::nullopt, "with grid_cells: the grid's upper corner (numbers)"),
      array_key("obstacle.point", 3, std::nullopt, "plane: a point of it; cylinder: a point of its axis (numbers)"),
      array_key("obstacle.normal", 3, std::nullopt, "plane: its normal, pointing to the body's side (numbers)"),
      array_key("obstacle.centre", 3, std::nullopt, "sphere: its centre (numbers)"),
      array_key("obstacle.axis", 3, std::nullopt, "cylinder: the direction of its axis (numbers)"),
      number_key("obstacle.radius", std::nullopt, "sphere, cylinder: the radius", above(0)),
      string_key("obstacle.distance", std::nullopt,
                 "distance: the signed distance d(x, y, z) to the obstacle, positive outside (an expression)"),
      array_key("obstacle.translation", 3, std::vector<ScalarInput>{0.0, 0.0, 0.0},
                "large deformation: the obstacle's rigid translation at full load; it moves with the load "
                "parameter (numbers)"),
      array_key("obstacle.path", 4 * 64, std::nullopt,
                "large deformation: instead of translation, a piecewise-linear path of the translation: knots of "
                "four numbers each, load t then dx, dy, dz (t increasing, the last at 1; the path starts at 0 at t "
                "= 0), e.g. [0.2, 0, 0, -0.2,  1, 2, 0, -0.2] presses in, then slides")
          .note("absent: translation grows linearly with the load"),
      array_key("obstacle.rotation_axis", 3, std::vector<ScalarInput>{0.0, 0.0, 1.0},
                "large deformation: the axis of the obstacle's rigid rotation (numbers)"),
      number_key("obstacle.rotation_angle", 0.0,
                 "large deformation: the obstacle's rotation at full load, in degrees, about rotation_axis "
                 "through rotation_centre (applied before the translation; both grow with the load)",
                 closed_interval(-36000, 36000)),
      array_key("obstacle.rotation_centre", 3, std::vector<ScalarInput>{0.0, 0.0, 0.0},
                "large deformation: a point of the rotation axis (numbers)"),
      boolean_key("obstacle.allow_initial_penetration", false,
                  "accept nodes that start inside the obstacle (the constraint pushes them out) instead of an error"),
      scalar_key("obstacle.upper", std::nullopt, "obstacle problem: u <= upper (a number or an expression)")
          .note("absent: none"),
      scalar_key("obstacle.lower", std::nullopt, "obstacle problem: u >= lower (a number or an expression)")
          .note("absent: none"),
  };
}

void read_pairs(ParameterSection& k, RunConfig& c) {
  for (auto& p : k.table_array("pair")) {
    PairInput in;
    in.slave = p.string("slave");
    in.master = p.string("master");
    in.type = p.string("type");
    in.basis = p.string("basis");
    if (in.basis == "standard" && in.type == "contact")
      p.fail("basis",
             "the standard multiplier basis is for type = \"glued\" only: with it the weak "
             "non-penetration condition does not decouple into one box per slave node; use "
             "basis = \"dual\" for contact");
    in.crosspoints = p.string("crosspoints");
    in.search_distance = p.number("search_distance");
    in.where = p.path();
    p.check_all_used();
    c.contact.pairs.push_back(in);
  }
}

void read_rigid_obstacle(ParameterSection& top, ParameterSection& k, RunConfig& c) {
  auto s = top.section("obstacle");
  auto& o = c.obstacle;
  o.type = s.string("type");
  auto vec3 = [&](const char* key) { return numbers3(s, key); };
  if (o.type == "plane") {
    o.point = vec3("point");
    o.normal = vec3("normal");
  } else if (o.type == "sphere") {
    o.centre = vec3("centre");
    o.radius = s.number("radius");
  } else if (o.type == "cylinder") {
    o.point = vec3("point");
    o.axis = vec3("axis");
    o.radius = s.number("radius");
  } else if (o.type == "stl" || o.type == "surface" || o.type == "level-set") {
    o.file = s.file_path("file");
  } else {
    o.distance = s.string("distance");
  }
  if (s.has("grid_cells")) {
    for (double v : vec3("grid_cells")) {
      if (v != std::floor(v) || v < 0 || v > 4096) s.fail("grid_cells", "expected whole numbers from 0 to 4096");
      o.grid_cells.push_back(static_cast<int>(v));
    }
    if (!s.has("grid_lower") || !s.has("grid_upper"))
      s.fail("grid_cells", "give grid_lower and grid_upper, the corners of the sampling grid");
    o.grid_lower = vec3("grid_lower");
    o.grid_upper = vec3("grid_upper");
  }
  o.allow_initial_penetration = s.boolean("allow_initial_penetration");
  o.translation = vec3("translation");
  if (s.has("path")) {
    if (o.translation != std::vector<double>{0.0, 0.0, 0.0})
      s.fail("path", "give either a translation or a path, not both");
    for (const auto& knot : read_path(s, "path")) o.path.insert(o.path.end(), knot.begin(), knot.end());
  }
  o.rotation_axis = vec3("rotation_axis");
  o.rotation_angle = s.number("rotation_angle");
  o.rotation_centre = vec3("rotation_centre");
  if (o.rotation_angle != 0.0 && o.rotation_axis == std::vector<double>{0.0, 0.0, 0.0})
    s.fail("rotation_axis", "the rotation axis must be a non-zero vector");
  s.check_all_used();
  if (!k.has("boundaries")) k.fail("boundaries", "missing required list of contact boundary names");
  for (auto& e : k.scalar_array("boundaries")) {
    if (!std::holds_alternative<std::string>(e)) k.fail("boundaries", "expected boundary names (strings)");
    c.contact.boundaries.push_back(std::get<std::string>(e));
  }
  c.contact.search_distance = k.number("search_distance");
}

void read_constraints(ParameterSection& top, RunConfig& c) {
  if (c.problem == "signorini") {
    auto k = top.section("contact");
    read_pairs(k, c);
    if (top.has("obstacle") || c.contact.pairs.empty()) read_rigid_obstacle(top, k, c);
    k.check_all_used();
  } else if (c.problem == "obstacle") {
    auto s = top.section("obstacle");
    if (s.has("upper")) c.obstacle.upper = s.scalar("upper");
    if (s.has("lower")) c.obstacle.lower = s.scalar("lower");
    if (!c.obstacle.upper && !c.obstacle.lower) s.fail("upper", "give upper and/or lower obstacle functions");
    s.check_all_used();
  }
}

const std::vector<std::string> kLinearSolvers{"mg", "mg-cg", "direct"};
// petsc-*: PETSc's VI Newton methods, run by contactmg-petsc (petsc/petsc_vi.hh);
// contactmg itself refuses them with a pointer there (check_solver_available).
const std::vector<std::string> kConstrainedSolvers{"tnnmg",   "mmg",        "pgs",       "pdas-cholmod",
                                                   "pdas-mg", "petsc-rsls", "petsc-ssls"};

/// The coarsest solved level's tolerance under tolerance = "discretization"
/// (it has no coarser solution to measure a discretization error against).
constexpr double kDiscretizationCoarseTolerance = 1e-10;

KeyDecl tolerance_key() {
  KeyDecl k = number_key("solver.tolerance", contact::ContactSolveOptions{}.tolerance,
                         "stop on this energy-norm correction, relative to the first one (mg) or to the iterate "
                         "(tnnmg, mmg, pgs); mg-cg: relative residual; pdas: |F(x)| relative to the load; "
                         "\"discretization\" (nested tnnmg, mmg, pgs): on each level after the first, stop when the "
                         "algebraic error estimate is below discretization_fraction of the discretization error "
                         "estimate (the first level: 1e-10)",
                         open_interval(0, 1));
  k.choices = {"discretization"};
  return k;
}

// The keys of the constrained solvers (tnnmg, mmg, pdas) and of the large-deformation outer loop.
std::vector<KeyDecl> constrained_solver_keys() {
  return {
      integer_key("solver.nonlinear_pre_smoothing", solver::TnnmgOptions{}.pre_smoothing,
                  "tnnmg: projected Gauss-Seidel sweeps before the truncated linear correction (read for every "
                  "constrained solver, so that one file serves `contactmg compare`)",
                  closed_interval(0, 100)),
      integer_key("solver.nonlinear_post_smoothing", solver::TnnmgOptions{}.post_smoothing,
                  "tnnmg: projected sweeps after the line search", closed_interval(0, 100)),
      string_key("solver.linear_correction", "cycle",
                 "tnnmg: the truncated linear problem by linear_steps cycles, or by as many CG iterations "
                 "preconditioned by one cycle each (pcg: needs smoother = \"symmetric\", pre = post smoothing)",
                 {"cycle", "pcg"}),
      integer_key("solver.linear_steps", solver::TnnmgOptions{}.linear_cycles,
                  "tnnmg: cycles (or CG iterations) per iteration", closed_interval(1, 100)),
      integer_key("solver.coarse_cg_steps", solver::TnnmgOptions{}.coarse_cg_steps,
                  "tnnmg (linear_correction = \"cycle\"): after a change of the truncation, the coarsest "
                  "level is solved by CG preconditioned by its old Cholesky factor, and the factor is renewed only "
                  "when that needs more than this many steps (0: a new factor at every change)",
                  closed_interval(0, 1000)),
      string_key("solver.truncation_update", "incremental",
                 "tnnmg, mmg, pdas-mg: how a change of the truncation reaches the coarse matrices: per level "
                 "the cheaper of the two ways below, by an estimate of the entries each visits (incremental), "
                 "exact rank-two updates per changed dof carried down every level (rank-two), the affected rows "
                 "recomputed on every level (dirty-rows), or everything (full); the same matrices to round-off, "
                 "for comparison studies",
                 {"incremental", "rank-two", "dirty-rows", "full"}),
      string_key("solver.outer", "trust-region",
                 "large deformation: the outer loop, the trust-region SQP loop or load-stepped Newton (full "
                 "steps, damped only against inverted cells: the competitor)",
                 {"trust-region", "newton"}),
      boolean_key("solver.projection_derivative", true,
                  "large deformation with [[contact.pair]]: constrain each slave node along the mortar "
                  "projection's derivative (the master normals over (n·m), contact/deformed_mortar_pairs.hh) "
                  "instead of its frozen slave normal"),
      boolean_key("solver.obstacle_curvature", true,
                  "large deformation: the obstacle's curvature in the outer model (the Hessian of the Lagrangian; "
                  "quadratic convergence against curved obstacles), with rho and the filter on the Lagrangian"),
      boolean_key("solver.pair_curvature", false,
                  "large deformation with [[contact.pair]]: the multiplier part of the Hessian of the Lagrangian "
                  "(-sum lambda_p times the second derivative of the weighted gap: the surfaces' rotation, "
                  "stretch and sliding under pressure) in the outer model, with rho and the filter on the "
                  "Lagrangian; fewer outer iterations on sliding and curved contacts, off by default (see "
                  "contact/large_deformation.hh)"),
  };
}

std::vector<KeyDecl> solver_keys() {
  std::vector<std::string> all = kLinearSolvers;
  all.insert(all.end(), kConstrainedSolvers.begin(), kConstrainedSolvers.end());
  std::vector<KeyDecl> keys{
      string_key("solver.type", std::nullopt,
                 "linear problems: mg, mg-cg, direct; signorini, obstacle: tnnmg, mmg, pgs, pdas-cholmod, pdas-mg, "
                 "petsc-rsls, petsc-ssls (PETSc, in contactmg-petsc)",
                 all)
          .note("default: \"tnnmg\" for signorini and obstacle, \"mg-cg\" otherwise"),
      tolerance_key(),
      number_key("solver.discretization_fraction", solver::LoopOptions{}.discretization_fraction,
                 "tolerance = \"discretization\": the algebraic error estimate rate/(1-rate)*|correction|_A must "
                 "fall below this fraction of the level's discretization error estimate |x_k - P x_(l-1)|_A",
                 open_interval(0, 1)),
      integer_key("solver.max_iterations", contact::ContactSolveOptions{}.max_iterations,
                  "the most iterations (pdas: active-set steps)", closed_interval(1, 1e6)),
      integer_key("solver.pre_smoothing", solver::MultigridOptions{}.pre_smoothing,
                  "Gauss-Seidel sweeps before the coarse correction, every level (the linear cycle, also inside "
                  "tnnmg and pdas-mg; mmg: projected sweeps); not both 0",
                  closed_interval(0, 100)),
      integer_key("solver.post_smoothing", solver::MultigridOptions{}.post_smoothing,
                  "sweeps after the coarse correction (as pre_smoothing)", closed_interval(0, 100)),
      string_key("solver.cycle", "V", "the linear cycle (mg, mg-cg, inside tnnmg and pdas-mg)", {"V", "W"}),
      string_key("solver.smoother", "symmetric",
                 "the sweep direction of the linear cycle of mg and mg-cg (constrained solvers: only checked for "
                 "linear_correction = \"pcg\")",
                 {"symmetric", "forward", "backward"}),
      integer_key("solver.coarsest_dofs", SolverInput{}.coarsest_dofs,
                  "the largest coarsest level solved by Cholesky: below a coarsest mesh level with more dofs, "
                  "smoothed-aggregation levels (rigid-body modes) are added until the coarsest has at most this "
                  "many (mg, mg-cg, tnnmg, pdas-mg; not mmg, whose obstacle restriction needs the mesh levels; "
                  "0: never)",
                  closed_interval(0, 1e8)),
      string_key("solver.levels", "finest", "solve on the finest level only, or on every level from first_level",
                 {"finest", "all"}),
      integer_key("solver.first_level", 1, "with levels = \"all\": the first level solved", closed_interval(0, 12)),
      boolean_key("solver.nested", false, "start each solved level from the previous level's solution, prolongated"),
      boolean_key("solver.verbose", true, "print the iteration tables (--quiet also turns them off)"),
      boolean_key("solver.compare_linear", false,
                  "signorini, obstacle: also solve without the constraints by linear multigrid, report both times"),
      number_key("solver.pdas_c", solver::PdasOptions{}.c, "pdas: the complementarity parameter, relative to diag A",
                 above(0)),
  };
  for (KeyDecl& k : constrained_solver_keys()) keys.push_back(std::move(k));
  return keys;
}

void read_tnnmg_keys(ParameterSection& s, SolverInput& v) {
  v.nonlinear_pre_smoothing = static_cast<int>(s.integer("nonlinear_pre_smoothing"));
  v.nonlinear_post_smoothing = static_cast<int>(s.integer("nonlinear_post_smoothing"));
  v.linear_correction = s.string("linear_correction");
  v.linear_steps = static_cast<int>(s.integer("linear_steps"));
  v.coarse_cg_steps = static_cast<int>(s.integer("coarse_cg_steps"));
  v.truncation_update = s.string("truncation_update");
  if (v.linear_correction == "pcg" && (v.smoother != "symmetric" || v.pre_smoothing != v.post_smoothing))
    s.fail("linear_correction",
           "pcg needs a symmetric cycle: smoother = \"symmetric\" and pre_smoothing = "
           "post_smoothing");
}

void read_solver(ParameterSection& top, RunConfig& c) {
  auto s = top.section_or_empty("solver");
  auto& v = c.solver;
  // Read against both kinds (the declared choices), then checked against the
  // problem's: a solver of the other kind names the problem type, which may
  // be the default (elasticity) of a file that does not set it.
  v.type = s.string("type", c.constrained() ? "tnnmg" : "mg-cg");
  const auto& mine = c.constrained() ? kConstrainedSolvers : kLinearSolvers;
  if (std::find(mine.begin(), mine.end(), v.type) == mine.end())
    s.fail("type", fmt::format("'{}' is not one of: {} (the solvers of a {} problem; problem.type = \"{}\"{})", v.type,
                               fmt::join(mine, ", "), c.constrained() ? "constrained" : "linear", c.problem,
                               c.problem_defaulted ? ", the default: the file does not set it" : ""));
  const auto tolerance = s.number_or_choice("tolerance");
  v.discretization_stop = std::holds_alternative<std::string>(tolerance);
  v.tolerance = v.discretization_stop ? kDiscretizationCoarseTolerance : std::get<double>(tolerance);
  v.discretization_fraction = s.number("discretization_fraction");
  v.max_iterations = static_cast<int>(s.integer("max_iterations"));
  v.pre_smoothing = static_cast<int>(s.integer("pre_smoothing"));
  v.post_smoothing = static_cast<int>(s.integer("post_smoothing"));
  if (v.pre_smoothing + v.post_smoothing == 0)
    s.fail("pre_smoothing", "need pre_smoothing, post_smoothing >= 0 and not both 0");
  v.cycle = s.string("cycle");
  v.smoother = s.string("smoother");
  v.coarsest_dofs = static_cast<int>(s.integer("coarsest_dofs"));
  v.levels = s.string("levels");
  v.first_level = static_cast<int>(s.integer("first_level"));
  // A level study that starts past the finest level would solve the finest
  // alone without saying so (the default, 1, on an unrefined mesh does that by design).
  if (v.levels == "all" && s.has("first_level") && v.first_level > c.levels)
    s.fail("first_level", fmt::format("level {} does not exist: mesh.levels = {} gives levels 0..{}", v.first_level,
                                      c.levels, c.levels));
  v.nested = s.boolean("nested");
  if (v.discretization_stop && !v.nested)
    s.fail("tolerance", "\"discretization\" needs solver.nested = true (each level's start is the coarser solution)");
  if (v.discretization_stop && (!c.constrained() || v.type.rfind("pdas", 0) == 0 || v.type.rfind("petsc", 0) == 0))
    s.fail("tolerance", fmt::format("\"discretization\" is for the monotone solvers tnnmg, mmg, pgs, not {}", v.type));
  v.verbose = s.boolean("verbose");
  if (c.constrained()) v.compare_linear = s.boolean("compare_linear");
  if (v.type.rfind("pdas", 0) == 0) v.pdas_c = s.number("pdas_c");
  // TNNMG's own keys are read for every constrained solver, so that one
  // file serves `contactmg compare` (which switches solver.type); the
  // other solvers do not use them.
  if (c.constrained()) read_tnnmg_keys(s, v);
  v.outer = s.string("outer");
  v.obstacle_curvature = s.boolean("obstacle_curvature");
  v.projection_derivative = s.boolean("projection_derivative");
  v.pair_curvature = s.boolean("pair_curvature");
  s.check_all_used();
}

std::vector<KeyDecl> output_keys() {
  return {
      array_key("verification.exact", 3, std::nullopt,
                "an exact solution (expressions) to report the nodal error against, and the spread of the cell "
                "stresses (a patch test)"),
      array_key("verification.gradient", 9, std::vector<ScalarInput>{},
                "the exact du_i/dx_j, row-major d x d (expressions): adds the L2 and energy errors"),
      number_key("verification.hertz.radius", std::nullopt,
                 "compare with Hertz: the body's radius of curvature at the first point of contact", above(0)),
      number_key("verification.hertz.counter_radius", std::numeric_limits<double>::infinity(),
                 "Hertz: the radius of the obstacle or the other body (1/R = 1/radius + 1/counter_radius; inf: flat)",
                 above(0)),
      string_key("output.name", std::nullopt, "the base name of the XDMF/HDF5 files")
          .note("default: the parameter file's stem"),
      boolean_key("output.write", true, "write the solution as XDMF/HDF5"),
      boolean_key("output.per_level", false, "with solver.levels = \"all\": one file per solved level"),
  };
}

// E* needs the materials of the bodies in contact; with several different
// materials the file would also have to say which body is which, so only a
// single material (or several equal ones) is accepted.
HertzInput read_hertz(ParameterSection& s, const RunConfig& c) {
  if (c.problem != "signorini") s.fail("radius", "a Hertz comparison needs problem.type = \"signorini\"");
  HertzInput h;
  h.radius = s.number("radius");
  h.counter_radius = s.number("counter_radius");
  s.check_all_used();
  int contacts = c.has_obstacle() ? 1 : 0;
  for (const auto& p : c.contact.pairs) contacts += p.type == "contact" ? 1 : 0;
  if (contacts != 1)
    throw InputError(
        fmt::format("{}: [verification.hertz]: Hertz's formulas describe one contact (the obstacle or "
                    "one [[contact.pair]] of type \"contact\"), this problem has {}",
                    c.file, contacts));
  h.deformable_bodies = c.has_obstacle() ? 1 : 2;
  const MaterialInput& first = c.materials.front();
  for (const MaterialInput& m : c.materials)
    if (m.young != first.young || m.poisson != first.poisson)
      throw InputError(
          fmt::format("{}: [verification.hertz]: E and nu are taken from the material of the contact "
                      "bodies, but [materials.{}] (young = {}, poisson = {}) and [materials.{}] (young = "
                      "{}, poisson = {}) differ; give the bodies one material",
                      c.file, first.name, first.young, first.poisson, m.name, m.young, m.poisson));
  h.young = first.young;
  h.poisson = first.poisson;
  return h;
}

void read_output(ParameterSection& top, RunConfig& c) {
  if (auto s = top.optional_section("verification")) {
    if (auto h = s->optional_section("hertz")) c.hertz = read_hertz(*h, c);
    if (!c.hertz || s->has("exact")) c.exact_solution = s->scalar_array("exact");
    c.exact_gradient = s->scalar_array("gradient");
    s->check_all_used();
  }
  auto s = top.section_or_empty("output");
  const std::string stem = fs::path(c.file).stem().string();
  c.output_name = s.string("name", stem);
  // A file name in the output directory, never a path out of it.
  if (c.output_name.find('/') != std::string::npos || c.output_name == "." || c.output_name == "..")
    s.fail("name",
           fmt::format("'{}' is a path: give a file name (the files go into the --output directory)", c.output_name));
  c.write_output = s.boolean("write");
  c.output_per_level = s.boolean("per_level");
  s.check_all_used();
  if (c.output_name.empty()) c.output_name = stem;
}

}  // namespace

const std::vector<KeyDecl>& run_config_keys() {
  static const std::vector<KeyDecl> keys = [] {
    std::vector<KeyDecl> all;
    for (auto part : {problem_keys(), mesh_keys(), material_keys(), boundary_keys(), load_keys(), contact_keys(),
                      obstacle_keys(), solver_keys(), output_keys()})
      all.insert(all.end(), part.begin(), part.end());
    return all;
  }();
  return keys;
}

// What a large-deformation run (a material model other than linear) can do
// today, checked once the whole file is read.
void check_large_deformation(const RunConfig& c) {
  if (!c.large_deformation()) {
    if (c.obstacle.moves())
      throw InputError(
          fmt::format("{}: [obstacle]: translation, path and rotation_angle move the obstacle with the load parameter, "
                      "which only large-deformation runs have (a [materials.NAME] model = \"svk\" or "
                      "\"neo-hooke\")",
                      c.file));
    if (c.solver.outer != "trust-region")
      throw InputError(fmt::format(
          "{}: [solver]: outer = \"{}\" is the outer loop of large-deformation runs (a [materials.NAME] model "
          "= \"svk\" or \"neo-hooke\"); this run is linear",
          c.file, c.solver.outer));
    return;
  }
  if (c.solver.discretization_stop)
    throw InputError(
        fmt::format("{}: [solver]: tolerance = \"discretization\" is for linear problems; a "
                    "large-deformation run stops each load step at a number",
                    c.file));
}

RunConfig read_run_config(const std::string& file, const std::vector<std::string>& overrides) {
  const ParameterFile parsed = parse_parameter_file(file, overrides);
  ParameterSection top(parsed, run_config_keys());
  RunConfig c;
  c.file = file;
  read_problem(top, c);
  read_mesh(top, c);
  read_materials(top, c);
  read_boundaries(top, c);
  read_load(top, c);
  read_constraints(top, c);
  read_solver(top, c);
  read_output(top, c);
  top.check_all_used();
  check_large_deformation(c);
  c.effective = top.record();
  return c;
}

std::string config_file_text(const RunConfig& c) {
  std::vector<std::string> sets;
  for (const auto& path : c.effective.overridden) sets.push_back(fmt::format("{}", fmt::join(path, ".")));
  std::string header = fmt::format("The effective configuration of {} (contactmg run --print-config).\n", c.file);
  if (!sets.empty()) header += fmt::format("Overridden on the command line: {}.\n", fmt::join(sets, ", "));
  header += "Each key's source follows it: default, file:LINE (of that file) or --set. Mesh files are absolute.\n";
  return config_as_toml(c.effective, header);
}

}  // namespace cmg::apps
