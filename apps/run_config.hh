// The contents of a `contactmg run` parameter file, read and checked once.
// Every key is declared once in run_config.cc (type, default, range, help:
// `contactmg help [KEY]` prints them); the effective configuration, each key
// with its source, is kept in RunConfig::effective (`--print-config`).
//
// Layout of the file (every key is checked; unknown keys are errors):
//
//   [problem]   type = "elasticity" | "laplace" | "signorini" (elastic body
//               against a rigid obstacle) | "obstacle" (scalar obstacle problem)
//   [obstacle]  signorini: type = plane (point, normal) | sphere (centre,
//               radius) | cylinder (point, axis, radius) | distance (an
//               expression d(x,y,z), positive outside), allow_initial_penetration;
//               obstacle problem: upper and/or lower (expressions)
//   [contact]   boundaries = [...], search_distance (signorini)
//   [[contact.pair]]  signorini, two bodies of one mesh: slave, master
//               (boundary names), type = "contact" | "glued", basis =
//               "dual" (default) | "standard" (Lagrange multipliers; glued
//               only: D_SS⁻¹ couples the whole interface densely, see
//               transfer/basis_change.hh), crosspoints = "keep" | "remove",
//               search_distance
//   [mesh]      file (relative to the parameter file), size, levels,
//               tet_refinement, node_ordering, parameters = { N = 4 } (a .geo's
//               DefineConstant values)
//   [[body]]    instead of [mesh] file: one entry per body, name, file,
//               size (default: [mesh] size), parameters, material (a
//               [materials.NAME] for all its cells). Physical names are then
//               "body/name", or "name" alone where only one body has it (see
//               grid/bodies.hh); all bodies need the same cell type.
//   [materials.NAME]   per gmsh physical name of a volume (or "default"):
//               young, poisson (elasticity), conductivity (laplace)
//   [[boundary]] name, type = "dirichlet" | "neumann",
//               x/y/z (dirichlet, per fixed component; laplace: value)
//               or a rigid motion of the boundary (path, rotation_angle,
//               rotation_axis, rotation_centre: all components fixed),
//               traction = [..] (neumann; laplace: flux)
//   [load]      body_force = [..] (elasticity), source (laplace)
//   [solver]    type, tolerance, max_iterations, pre_smoothing,
//               post_smoothing, cycle, smoother, coarsest_dofs, levels,
//               nested, verbose;
//               tnnmg: nonlinear_pre/post_smoothing, linear_correction =
//               "cycle" | "pcg", linear_steps, coarse_cg_steps
//   [verification]  exact = [...], gradient = [...] (exact solution);
//               [verification.hertz] radius, counter_radius (signorini:
//               the Hertz comparison of the one contact)
//   [output]    name, write, per_level
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "apps/parameters.hh"
#include "contact/expression.hh"
#include "contact/rigid_motion.hh"

namespace cmg::apps {

struct MaterialInput {
  std::string name;  ///< physical name, or "default"
  double young = 0, poisson = 0, conductivity = 1;
  /// linear | svk | neo-hooke (contact::make_material); anything but linear
  /// makes the run a large-deformation one (contact/large_deformation.hh).
  std::string model = "linear";
};

struct BoundaryInput {
  std::string name;
  std::string type;                                    ///< dirichlet | neumann
  std::vector<std::optional<ScalarInput>> components;  ///< dirichlet: x,y,z (or value); neumann: traction
  std::optional<contact::RigidMotion> motion;          ///< dirichlet: the boundary moved rigidly instead
  std::string where;                                   ///< file:line for messages
};

/// [obstacle]: a rigid obstacle (signorini) or the obstacle function of the
/// scalar obstacle problem.
struct ObstacleInput {
  std::string type;  ///< signorini: plane | sphere | cylinder | distance | stl | level-set
  std::vector<double> point, normal, centre, axis;
  double radius = 0.0;
  std::string distance;  ///< signed-distance expression
  std::string file;      ///< stl, level-set: the resolved path
  std::vector<double> grid_lower, grid_upper;
  std::vector<int> grid_cells;              ///< sample the obstacle on this grid (empty: exact)
  std::optional<ScalarInput> upper, lower;  ///< scalar obstacle problem: u ≤ upper, u ≥ lower
  bool allow_initial_penetration = false;
  std::vector<double> translation{0.0, 0.0, 0.0};  ///< large deformation: rigid motion at full load
  std::vector<double> rotation_axis{0.0, 0.0, 1.0};
  double rotation_angle = 0.0;  ///< degrees at full load, about rotation_axis through rotation_centre
  std::vector<double> rotation_centre{0.0, 0.0, 0.0};
  /// Knots of a piecewise-linear translation (t, dx, dy, dz), 4 numbers each
  /// (contact::RigidMotion::path); empty: `translation` grows with t.
  std::vector<double> path;
  bool moves() const {
    return translation != std::vector<double>{0.0, 0.0, 0.0} || rotation_angle != 0.0 || !path.empty();
  }
};

/// [[contact.pair]]: two deformable bodies (volumes of one mesh) coupled by
/// the mortar L2 projection: in contact (non-penetration) or glued (tied).
struct PairInput {
  std::string slave, master;         ///< boundary names
  std::string type = "contact";      ///< contact | glued
  std::string basis = "dual";        ///< dual | standard (glued only; dense interface coupling)
  std::string crosspoints = "keep";  ///< keep | remove (Wohlmuth's modification)
  double search_distance = 0.0;      ///< 0: the largest slave face diameter
  std::string where;
};

struct ContactInput {
  std::vector<std::string> boundaries;  ///< contact boundary names against the rigid obstacle
  double search_distance = 1e300;
  std::vector<PairInput> pairs;
};

/// [[body]]: one deformable body with its own mesh file.
struct BodyInput {
  std::string name;
  std::string file;                          ///< resolved path
  double mesh_size = 0.0;                    ///< 0: as in the .geo file
  std::map<std::string, double> parameters;  ///< overrides of the .geo's DefineConstant values
  std::string material;                      ///< empty: by the volumes' physical names
  std::string where;                         ///< "body[i]" for messages
};

struct SolverInput {
  std::string type;  ///< mg | mg-cg | direct (linear); tnnmg | mmg | pgs (contact)
  /// With discretization_stop: the coarsest solved level's (1e-10).
  double tolerance = 1e-8;
  /// tolerance = "discretization" (nested tnnmg, mmg, pgs): every level after
  /// the first stops when its algebraic error estimate is below
  /// discretization_fraction of its discretization error estimate
  /// (solver::LoopOptions::discretization_stop).
  bool discretization_stop = false;
  double discretization_fraction = 0.1;
  int max_iterations = 100;
  int pre_smoothing = 2, post_smoothing = 2;
  std::string cycle = "V";
  std::string smoother = "symmetric";
  /// The largest coarsest level factorised by Cholesky: below a coarsest
  /// mesh level with more dofs, smoothed-aggregation levels are added
  /// (solver::AlgebraicCoarsening; 0: never).
  int coarsest_dofs = 5000;
  std::string levels = "finest";  ///< finest | all
  int first_level = 1;            ///< with levels = "all": the first level solved
  bool nested = false;
  bool verbose = true;
  int nonlinear_pre_smoothing = 1;   ///< tnnmg: projected sweeps before the truncated cycle
  int nonlinear_post_smoothing = 0;  ///< tnnmg: projected sweeps after the line search
  /// tnnmg: the inexact solve of the truncated linear problem: `linear_steps`
  /// cycles ("cycle"), or as many CG iterations preconditioned by one cycle
  /// each ("pcg"; needs a symmetric cycle).
  std::string linear_correction = "cycle";
  int linear_steps = 1;
  /// tnnmg: CG steps with the old coarsest factor after a truncation change
  /// before the factor is renewed (solver::TnnmgOptions::coarse_cg_steps).
  int coarse_cg_steps = 8;
  /// tnnmg, mmg, pdas-mg: incremental | rank-two | dirty-rows | full (solver::TruncationUpdate).
  std::string truncation_update = "incremental";
  /// Constrained runs: also solve the same problem without its constraints
  /// by linear multigrid (same hierarchy, cycle and tolerance) and report
  /// both times: the benchmark of "what does contact cost".
  bool compare_linear = false;
  double pdas_c = 1.0;                 ///< pdas: the complementarity parameter (relative to diag A)
  std::string outer = "trust-region";  ///< large deformation: trust-region | newton
  bool obstacle_curvature = true;      ///< large deformation: the obstacle's curvature in the model
  bool projection_derivative = true;   ///< large deformation: pairs constrained along c_p (not n_p)
  bool pair_curvature = false;         ///< large deformation: −Σ λ_p ∇²g̃_p of the pairs in the model
};

/// [verification.hertz]: compare the finest level's contact with Hertz's
/// formulas (contact/hertz.hh). E and ν are those of the bodies' one material.
struct HertzInput {
  double radius = 0.0;  ///< radius of curvature of the body at the first point of contact
  double counter_radius = std::numeric_limits<double>::infinity();  ///< of the obstacle / other body; inf: flat
  double young = 0.0, poisson = 0.0;
  int deformable_bodies = 1;  ///< 1: against the rigid obstacle; 2: a [[contact.pair]], both of that material
};

struct RunConfig {
  std::string file;  ///< the parameter file
  std::string problem = "elasticity";
  bool problem_defaulted = false;  ///< problem.type not in the file
  std::string mesh_file;           ///< resolved path ([[body]]: the files joined by " + ")
  std::vector<BodyInput> bodies;   ///< [[body]] entries; empty: [mesh] file
  double mesh_size = 0.0;
  int levels = 0;                                    ///< refinements of the gmsh mesh
  std::map<std::string, double> geo_parameters;      ///< overrides of a .geo's DefineConstant values
  std::string tet_refinement = "shortest-diagonal";  ///< shortest-diagonal | bey (see grid/refinement.hh)
  std::string node_ordering = "breadth-first";       ///< breadth-first | refinement (grid/node_ordering.hh)
  std::vector<MaterialInput> materials;
  std::vector<BoundaryInput> boundaries;
  std::vector<ScalarInput> body_force;  ///< elasticity
  int load_steps = 10;                  ///< large deformation: equal load increments
  bool load_predictor = true;           ///< large deformation: secant predictor per load step
  ScalarInput source = 0.0;             ///< laplace
  SolverInput solver;
  ObstacleInput obstacle;
  ContactInput contact;
  bool constrained() const { return problem == "obstacle" || problem == "signorini"; }
  bool has_obstacle() const { return !obstacle.type.empty(); }
  /// A material model other than linear: the outer trust-region loop of
  /// contact/large_deformation.hh instead of one linear(ised) solve.
  bool large_deformation() const {
    for (const auto& m : materials)
      if (m.model != "linear") return true;
    return false;
  }
  /// [verification] exact = [...]: an exact solution (expressions) to report
  /// the nodal error against, and the spread of the cell stresses (a patch test).
  std::vector<ScalarInput> exact_solution;
  std::vector<ScalarInput> exact_gradient;  ///< du_i/dx_j, row-major d x d: adds L2 and energy errors
  std::optional<HertzInput> hertz;
  std::string output_name;
  bool write_output = true;
  bool output_per_level = false;
  /// Every key read, with the value used and its source (default, file line, --set).
  ConfigRecord effective;
};

/// A number or an expression string of a parameter file as an Expression
/// (throws std::runtime_error with muParser's message for a bad formula).
contact::Expression to_expression(const ScalarInput& in);

RunConfig read_run_config(const std::string& file, const std::vector<std::string>& overrides);

/// The declarations of all keys of a `contactmg run` parameter file (for `contactmg help`).
const std::vector<KeyDecl>& run_config_keys();

/// `--print-config`: the effective configuration as a parameter file that,
/// saved anywhere and run, gives the same result (mesh files absolute).
std::string config_file_text(const RunConfig& config);

}  // namespace cmg::apps
