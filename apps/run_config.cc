#include "apps/run_config.hh"

#include <filesystem>
#include <set>

#include <fmt/format.h>

namespace cmg::apps {

contact::Expression to_expression(const ScalarInput& in) {
  if (auto* d = std::get_if<double>(&in)) return contact::Expression(*d);
  return contact::Expression(std::get<std::string>(in));
}

namespace {

// E* needs the materials of the bodies in contact; with several different
// materials the file would also have to say which body is which, so only a
// single material (or several equal ones) is accepted.
HertzInput read_hertz(ParameterSection& s, const RunConfig& c) {
  if (c.problem != "signorini") s.fail("radius", "a Hertz comparison needs problem.type = \"signorini\"");
  HertzInput h;
  h.radius = s.number("radius");
  if (!(h.radius > 0)) s.fail("radius", "must be positive");
  h.counter_radius = s.number("counter_radius", h.counter_radius);
  if (!(h.counter_radius > 0)) s.fail("counter_radius", "must be positive (omit it, or inf, for a flat counter-body)");
  s.check_all_used();
  int contacts = c.has_obstacle() ? 1 : 0;
  for (const auto& p : c.contact.pairs) contacts += p.type == "contact" ? 1 : 0;
  if (contacts != 1)
    throw InputError(fmt::format("{}: [verification.hertz]: Hertz's formulas describe one contact (the obstacle or "
                                 "one [[contact.pair]] of type \"contact\"), this problem has {}",
                                 c.file, contacts));
  h.deformable_bodies = c.has_obstacle() ? 1 : 2;
  const MaterialInput& first = c.materials.front();
  for (const MaterialInput& m : c.materials)
    if (m.young != first.young || m.poisson != first.poisson)
      throw InputError(fmt::format("{}: [verification.hertz]: E and nu are taken from the material of the contact "
                                   "bodies, but [materials.{}] (young = {}, poisson = {}) and [materials.{}] (young = "
                                   "{}, poisson = {}) differ; give the bodies one material",
                                   c.file, first.name, first.young, first.poisson, m.name, m.young, m.poisson));
  h.young = first.young;
  h.poisson = first.poisson;
  return h;
}

}  // namespace

RunConfig read_run_config(const std::string& file, const std::vector<std::string>& overrides) {
  namespace fs = std::filesystem;
  const toml::value root = parse_parameter_file(file, overrides);
  ParameterSection top(root, "", file);
  RunConfig c;
  c.file = file;

  {
    auto s = top.section("problem");
    c.problem = s.string("type", "elasticity", {"elasticity", "laplace", "signorini", "obstacle"});
    s.check_all_used();
  }
  {
    auto resolve = [&](const std::string& mesh) {
      fs::path p(mesh);
      if (p.is_relative()) p = fs::path(file).parent_path() / p;
      return p.lexically_normal().string();
    };
    auto bodies = top.table_array("body");
    auto section = top.optional_section("mesh");
    if (!section && bodies.empty())
      top.fail("mesh", "give [mesh] file = \"...\" or one [[body]] entry per body");
    if (section) {
      auto& s = *section;
      if (bodies.empty()) {
        c.mesh_file = resolve(s.string("file"));
      } else if (s.has("file") || s.has("parameters")) {
        s.fail(s.has("file") ? "file" : "parameters",
               "with [[body]] entries, each body gives its own file and parameters");
      }
      c.mesh_size = s.number("size", 0.0);
      if (c.mesh_size < 0) s.fail("size", "must be >= 0 (0: as in the .geo file)");
      c.levels = static_cast<int>(s.integer("levels", 0));
      if (c.levels < 0 || c.levels > 12) s.fail("levels", "must be between 0 and 12");
      c.tet_refinement = s.string("tet_refinement", c.tet_refinement, {"bey", "shortest-diagonal"});
      if (auto g = s.optional_section("parameters")) {
        for (const std::string& k : g->keys()) c.geo_parameters[k] = g->number(k);
        g->check_all_used();
      }
      s.check_all_used();
    }
    std::set<std::string> names;
    for (auto& b : bodies) {
      BodyInput in;
      in.name = b.string("name");
      if (in.name.empty() || in.name.find('/') != std::string::npos)
        b.fail("name", "must be non-empty and without '/' (it separates body and physical names)");
      if (!names.insert(in.name).second) b.fail("name", fmt::format("a second body named '{}'", in.name));
      in.file = resolve(b.string("file"));
      in.mesh_size = b.number("size", c.mesh_size);
      if (in.mesh_size < 0) b.fail("size", "must be >= 0 (0: as in the .geo file)");
      if (auto g = b.optional_section("parameters")) {
        for (const std::string& k : g->keys()) in.parameters[k] = g->number(k);
        g->check_all_used();
      }
      in.material = b.string("material", "");
      in.where = b.path();
      b.check_all_used();
      c.mesh_file += (c.bodies.empty() ? "" : " + ") + in.file;
      c.bodies.push_back(std::move(in));
    }
  }
  {
    auto mats = top.section("materials");
    for (const std::string& name : mats.keys()) {
      auto m = mats.section(name);
      MaterialInput in;
      in.name = name;
      if (c.problem == "elasticity" || c.problem == "signorini") {
        in.young = m.number("young");
        in.poisson = m.number("poisson");
        if (!(in.young > 0)) m.fail("young", fmt::format("Young's modulus must be positive, got {}", in.young));
        if (!(in.poisson > -1 && in.poisson < 0.5))
          m.fail("poisson", fmt::format("Poisson ratio must lie in (-1, 0.5), got {}", in.poisson));
      } else {
        in.conductivity = m.number("conductivity", 1.0);
        if (!(in.conductivity > 0)) m.fail("conductivity", "must be positive");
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
        throw InputError(fmt::format("{}: [{}]: material '{}' of body '{}' has no [materials.{}]", file, b.where,
                                     b.material, b.name, b.material));
    }
  }
  for (auto& b : top.table_array("boundary")) {
    BoundaryInput in;
    in.name = b.string("name");
    in.type = b.string("type", std::nullopt, {"dirichlet", "neumann"});
    in.where = b.path();
    if (in.type == "dirichlet") {
      if (c.problem == "laplace" || c.problem == "obstacle") {
        in.components.push_back(b.scalar("value", 0.0));
      } else {
        for (const char* k : {"x", "y", "z"})
          in.components.push_back(b.has(k) ? std::optional<ScalarInput>(b.scalar(k)) : std::nullopt);
        bool any = false;
        for (auto& comp : in.components) any = any || comp.has_value();
        if (!any) b.fail("x", "a dirichlet boundary needs at least one of x, y, z");
      }
    } else {
      if (c.problem == "laplace" || c.problem == "obstacle") {
        in.components.push_back(b.scalar("flux"));
      } else {
        for (auto& v : b.scalar_array("traction", 3)) in.components.push_back(v);
      }
    }
    b.check_all_used();
    c.boundaries.push_back(in);
  }
  if (auto s = top.optional_section("load")) {
    if (c.problem == "elasticity" || c.problem == "signorini")
      c.body_force = s->scalar_array("body_force", 3, std::vector<ScalarInput>{0.0});
    else
      c.source = s->scalar("source", 0.0);
    s->check_all_used();
  }
  c.solver.type = c.constrained() ? "tnnmg" : "mg-cg";
  if (c.problem == "signorini") {
    auto k = top.section("contact");
    for (auto& p : k.table_array("pair")) {
      PairInput in;
      in.slave = p.string("slave");
      in.master = p.string("master");
      in.type = p.string("type", in.type, {"contact", "glued"});
      in.basis = p.string("basis", in.basis, {"dual", "standard"});
      if (in.basis == "standard" && in.type == "contact")
        p.fail("basis", "the standard multiplier basis is for type = \"glued\" only: with it the weak "
                        "non-penetration condition does not decouple into one box per slave node; use "
                        "basis = \"dual\" for contact");
      in.crosspoints = p.string("crosspoints", in.crosspoints, {"keep", "remove"});
      in.search_distance = p.number("search_distance", in.search_distance);
      in.where = p.path();
      p.check_all_used();
      c.contact.pairs.push_back(in);
    }
    if (top.has("obstacle") || c.contact.pairs.empty()) {
      auto s = top.section("obstacle");
      auto& o = c.obstacle;
      o.type = s.string("type", std::nullopt, {"plane", "sphere", "cylinder", "distance"});
      auto vec3 = [&](const char* key) {
        std::vector<double> v;
        for (auto& e : s.scalar_array(key, 3)) {
          if (!std::holds_alternative<double>(e)) s.fail(key, "expected numbers");
          v.push_back(std::get<double>(e));
        }
        while (v.size() < 3) v.push_back(0.0);
        return v;
      };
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
      } else {
        o.distance = s.string("distance");
      }
      if ((o.type == "sphere" || o.type == "cylinder") && !(o.radius > 0)) s.fail("radius", "must be positive");
      o.allow_initial_penetration = s.boolean("allow_initial_penetration", false);
      s.check_all_used();
      if (!k.has("boundaries")) k.fail("boundaries", "missing required list of contact boundary names");
      for (auto& e : k.scalar_array("boundaries", 64)) {
        if (!std::holds_alternative<std::string>(e)) k.fail("boundaries", "expected boundary names (strings)");
        c.contact.boundaries.push_back(std::get<std::string>(e));
      }
      c.contact.search_distance = k.number("search_distance", c.contact.search_distance);
    }
    k.check_all_used();
  } else if (c.problem == "obstacle") {
    auto s = top.section("obstacle");
    if (s.has("upper")) c.obstacle.upper = s.scalar("upper");
    if (s.has("lower")) c.obstacle.lower = s.scalar("lower");
    if (!c.obstacle.upper && !c.obstacle.lower) s.fail("upper", "give upper and/or lower obstacle functions");
    s.check_all_used();
  }
  if (auto s = top.optional_section("solver")) {
    auto& v = c.solver;
    if (c.constrained())
      v.type = s->string("type", v.type, {"tnnmg", "mmg", "pgs", "pdas-cholmod", "pdas-mg"});
    else
      v.type = s->string("type", v.type, {"mg", "mg-cg", "direct"});
    v.tolerance = s->number("tolerance", v.tolerance);
    if (!(v.tolerance > 0 && v.tolerance < 1)) s->fail("tolerance", "must lie in (0, 1)");
    v.max_iterations = static_cast<int>(s->integer("max_iterations", v.max_iterations));
    if (v.max_iterations < 1) s->fail("max_iterations", "must be at least 1");
    v.pre_smoothing = static_cast<int>(s->integer("pre_smoothing", v.pre_smoothing));
    v.post_smoothing = static_cast<int>(s->integer("post_smoothing", v.post_smoothing));
    if (v.pre_smoothing < 0 || v.post_smoothing < 0 || v.pre_smoothing + v.post_smoothing == 0)
      s->fail("pre_smoothing", "need pre_smoothing, post_smoothing >= 0 and not both 0");
    v.cycle = s->string("cycle", v.cycle, {"V", "W"});
    v.smoother = s->string("smoother", v.smoother, {"symmetric", "forward", "backward"});
    v.levels = s->string("levels", v.levels, {"finest", "all"});
    v.first_level = static_cast<int>(s->integer("first_level", v.first_level));
    if (v.first_level < 0) s->fail("first_level", "must be >= 0");
    v.nested = s->boolean("nested", v.nested);
    v.verbose = s->boolean("verbose", v.verbose);
    if (c.constrained()) v.compare_linear = s->boolean("compare_linear", false);
    if (v.type.rfind("pdas", 0) == 0) {
      v.pdas_c = s->number("pdas_c", v.pdas_c);
      if (!(v.pdas_c > 0)) s->fail("pdas_c", "must be positive");
    }
    // TNNMG's own keys are read for every constrained solver, so that one
    // file serves `contactmg compare` (which switches solver.type); the
    // other solvers do not use them.
    if (c.constrained()) {
      v.nonlinear_pre_smoothing = static_cast<int>(s->integer("nonlinear_pre_smoothing", v.nonlinear_pre_smoothing));
      v.nonlinear_post_smoothing =
          static_cast<int>(s->integer("nonlinear_post_smoothing", v.nonlinear_post_smoothing));
      if (v.nonlinear_pre_smoothing < 0 || v.nonlinear_post_smoothing < 0)
        s->fail("nonlinear_pre_smoothing", "must be >= 0");
      v.linear_correction = s->string("linear_correction", v.linear_correction, {"cycle", "pcg"});
      v.linear_steps = static_cast<int>(s->integer("linear_steps", v.linear_steps));
      if (v.linear_steps < 1) s->fail("linear_steps", "must be at least 1");
      if (v.linear_correction == "pcg" && (v.smoother != "symmetric" || v.pre_smoothing != v.post_smoothing))
        s->fail("linear_correction", "pcg needs a symmetric cycle: smoother = \"symmetric\" and pre_smoothing = "
                                     "post_smoothing");
    }
    s->check_all_used();
  }
  if (auto s = top.optional_section("verification")) {
    if (auto h = s->optional_section("hertz")) c.hertz = read_hertz(*h, c);
    if (!c.hertz || s->has("exact")) c.exact_solution = s->scalar_array("exact", 3);
    c.exact_gradient = s->scalar_array("gradient", 9, std::vector<ScalarInput>{});
    s->check_all_used();
  }
  if (auto s = top.optional_section("output")) {
    c.output_name = s->string("name", "");
    c.write_output = s->boolean("write", true);
    c.output_per_level = s->boolean("per_level", false);
    s->check_all_used();
  }
  if (c.output_name.empty()) c.output_name = fs::path(file).stem().string();
  top.check_all_used();
  return c;
}

}  // namespace cmg::apps
