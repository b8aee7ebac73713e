#include "grid/gmsh_reader.hh"

#include <fcntl.h>
#include <gmsh.h>
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>  // getpid, fork

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "grid/topology.hh"

namespace cmg::grid {

namespace {

// gmsh keeps global state and is not thread-safe. Recursive because a model
// record may be released (and remove its gmsh model) while a load holds it.
std::recursive_mutex& gmsh_mutex() {
  static std::recursive_mutex m;
  return m;
}
std::atomic<bool> gmsh_finalized{false};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("gmsh reader: '" + path + "': " + what);
}

// A straight curve (dim 1: a point and the unit direction) or a planar
// surface (dim 2: a point and the unit normal); flat = false for curved ones.
struct FlatEntity {
  bool flat = false;
  int dim = 0;
  double point[3] = {0, 0, 0}, axis[3] = {0, 0, 0};
  double size = 0.0;  // extent of the samples

  double distance(const double* x) const {
    double r[3], t = 0.0;
    for (int j = 0; j < 3; ++j) r[j] = x[j] - point[j], t += r[j] * axis[j];
    if (dim == 2) return std::abs(t);
    for (int j = 0; j < 3; ++j) r[j] -= t * axis[j];
    return std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  }
};

// One gmsh model kept alive for projection, shared by the projectors of all
// meshes loaded from it. Removes its gmsh model when the last user goes away.
struct ModelRecord {
  std::string name;                                // gmsh model name, unique per load (see open_model)
  std::string path;                                // for error messages
  std::string signature;                           // canonical path + parameters: identical CAD?
  std::map<int, std::vector<int>> surface_curves;  // cache for common_boundary
  std::map<std::pair<int, int>, FlatEntity> flat;  // cache for flat_entity

  // Make this model gmsh's current one; the caller holds the mutex.
  void select() const {
    std::string current;
    gmsh::model::getCurrent(current);
    if (current != name) gmsh::model::setCurrent(name);
  }
  ~ModelRecord() {
    if (gmsh_finalized) return;
    std::lock_guard lock(gmsh_mutex());
    gmsh::model::setCurrent(name);
    gmsh::model::remove();
  }
};

struct Session {
  Session() {
    gmsh::initialize(0, nullptr, false);  // no user gmshrc: reproducible runs
    gmsh::option::setNumber("General.Terminal", 0);
    // With AbortOnError (2 by default in the API) a syntax error throws out of
    // gmsh::open and leaves gmsh locked: every later open silently does
    // nothing. So errors are collected from the logger instead.
    gmsh::option::setNumber("General.AbortOnError", 0);
  }
  ~Session() {
    gmsh_finalized = true;
    gmsh::finalize();
  }
  std::map<std::string, std::weak_ptr<ModelRecord>> models;  // by signature
  int counter = 0;
};

Session& session() {  // call with the mutex held
  static Session s;
  return s;
}

double distance3(const double* a, const double* b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

// Is the curve (dim 1) straight or the surface (dim 2) planar? From samples
// of the parametrisation, whatever gmsh calls the entity (a Line or Plane of
// either kernel, but also a straight spline or a planar ruled surface of the
// built-in kernel): every sample within 1e-12 of the entity's size of the
// line / plane through the first sample and the ones farthest from it.
// Mutex held.
FlatEntity sample_flat(int dim, int tag) {
  FlatEntity out;
  out.dim = dim;
  std::vector<double> lo, hi, par, xyz;
  gmsh::model::getParametrizationBounds(dim, tag, lo, hi);
  if (int(lo.size()) != dim || int(hi.size()) != dim) return out;
  constexpr int n = 17;
  if (dim == 1)
    for (int i = 0; i < n; ++i) par.push_back(lo[0] + (hi[0] - lo[0]) * i / (n - 1));
  else
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        par.push_back(lo[0] + (hi[0] - lo[0]) * i / (n - 1)), par.push_back(lo[1] + (hi[1] - lo[1]) * j / (n - 1));
  gmsh::model::getValue(dim, tag, par, xyz);
  const size_t m = xyz.size() / 3;
  if (m < 3 || xyz.size() != 3 * par.size() / size_t(dim)) return out;
  for (double v : xyz)
    if (!std::isfinite(v)) return out;
  const double* x0 = xyz.data();
  size_t far = 1;
  for (size_t k = 1; k < m; ++k)
    if (distance3(x0, &xyz[3 * k]) > distance3(x0, &xyz[3 * far])) far = k;
  const double size = distance3(x0, &xyz[3 * far]);
  if (!(size > 0.0)) return out;  // a closed curve sampled at one point only
  const double tol = 1e-12 * size;
  out.size = size;
  std::copy(x0, x0 + 3, out.point);
  for (int j = 0; j < 3; ++j) out.axis[j] = (xyz[3 * far + j] - x0[j]) / size;
  // The sample farthest from the line.
  double best[3] = {0, 0, 0}, best_len = 0.0;
  for (size_t k = 1; k < m; ++k) {
    double r[3], t = 0.0;
    for (int j = 0; j < 3; ++j) t += (xyz[3 * k + j] - x0[j]) * out.axis[j];
    for (int j = 0; j < 3; ++j) r[j] = xyz[3 * k + j] - x0[j] - t * out.axis[j];
    const double l = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    if (l > best_len) best_len = l, std::copy(r, r + 3, best);
  }
  if (dim == 1) {
    out.flat = best_len <= tol;
    return out;
  }
  if (best_len <= tol) return out;  // a surface squeezed onto a line: not a plane
  const double* d = out.axis;
  double nrm[3] = {d[1] * best[2] - d[2] * best[1], d[2] * best[0] - d[0] * best[2], d[0] * best[1] - d[1] * best[0]};
  const double nl = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
  for (int j = 0; j < 3; ++j) out.axis[j] = nrm[j] / nl;
  out.flat = true;
  for (size_t k = 1; k < m && out.flat; ++k) out.flat = out.distance(&xyz[3 * k]) <= tol;
  return out;
}

class GmshProjector final : public BoundaryProjector {
 public:
  explicit GmshProjector(std::shared_ptr<ModelRecord> r) : record_(std::move(r)) {}

  // Straight curves and planar surfaces: points on them (to 1e-10 of the
  // entity's size, e.g. every midpoint of a refined straight edge) are left
  // exactly where they are. The built-in kernel's closest point is iterative
  // and ~1e-10 off: projected, the node at x = 0 of a refined square sat at
  // x = -2.4e-10, and interior nodes inherit such errors. On curved entities
  // a projected point is kept only if it is measurably closer to the entity
  // than the point it came from (projecting it again moves it by less than
  // half of what the first projection did): a point already on the entity (a
  // midpoint on a cylinder's generator, say) stays exactly where it is.
  void project(const GeometricEntity& e, std::vector<Point>& points) const override {
    if (points.empty()) return;
    if (e.dim != 1 && e.dim != 2)
      throw std::invalid_argument("BoundaryProjector::project: entity dimension must be 1 or 2");
    std::lock_guard lock(gmsh_mutex());
    record_->select();
    const FlatEntity& flat = flat_entity(e);
    std::vector<double> xyz, out, again, par;
    std::vector<size_t> moving;  // the points to project
    for (size_t i = 0; i < points.size(); ++i) {
      if (flat.flat && flat.distance(points[i].data()) <= 1e-10 * flat.size) continue;
      moving.push_back(i);
      xyz.insert(xyz.end(), points[i].begin(), points[i].end());
    }
    if (moving.empty()) return;
    gmsh::model::getClosestPoint(e.dim, e.tag, xyz, out, par);
    if (out.size() == xyz.size()) gmsh::model::getClosestPoint(e.dim, e.tag, out, again, par);
    if (out.size() != xyz.size() || again.size() != xyz.size())
      throw std::runtime_error("BoundaryProjector of '" + record_->path + "': gmsh cannot project onto entity (" +
                               std::to_string(e.dim) + ", " + std::to_string(e.tag) + ")");
    for (size_t i = 0; i < moving.size(); ++i) {
      const double moved = distance3(&xyz[3 * i], &out[3 * i]), left = distance3(&out[3 * i], &again[3 * i]);
      if (std::isfinite(moved) && (flat.flat || left < 0.5 * moved))
        for (int j = 0; j < 3; ++j) points[moving[i]][j] = out[3 * i + j];
    }
  }

  GeometricEntity common_boundary(const GeometricEntity& a, const GeometricEntity& b, const Point& p) const override {
    if (a.dim != 2 || b.dim != 2) return {-1, -1};
    std::lock_guard lock(gmsh_mutex());
    record_->select();
    const std::vector<int>& ca = curves_of(a.tag);
    const std::vector<int>& cb = curves_of(b.tag);
    std::vector<int> common;
    std::set_intersection(ca.begin(), ca.end(), cb.begin(), cb.end(), std::back_inserter(common));
    if (common.empty()) return {-1, -1};
    if (common.size() == 1) return {1, common[0]};
    int best = common[0];
    double best_d2 = INFINITY;
    for (int c : common) {
      std::vector<double> out, par;
      gmsh::model::getClosestPoint(1, c, {p[0], p[1], p[2]}, out, par);
      if (out.size() != 3) continue;
      const double d2 =
          (out[0] - p[0]) * (out[0] - p[0]) + (out[1] - p[1]) * (out[1] - p[1]) + (out[2] - p[2]) * (out[2] - p[2]);
      if (d2 < best_d2) best_d2 = d2, best = c;
    }
    return {1, best};
  }

 private:
  const FlatEntity& flat_entity(const GeometricEntity& e) const {  // mutex held
    auto it = record_->flat.find({e.dim, e.tag});
    if (it != record_->flat.end()) return it->second;
    return record_->flat[{e.dim, e.tag}] = sample_flat(e.dim, e.tag);
  }

  const std::vector<int>& curves_of(int surface) const {  // mutex held
    auto it = record_->surface_curves.find(surface);
    if (it != record_->surface_curves.end()) return it->second;
    gmsh::vectorpair out;
    gmsh::model::getBoundary({{2, surface}}, out, false, false, false);
    std::vector<int> curves;
    for (auto [d, t] : out)
      if (d == 1) curves.push_back(std::abs(t));
    std::sort(curves.begin(), curves.end());
    curves.erase(std::unique(curves.begin(), curves.end()), curves.end());
    return record_->surface_curves[surface] = std::move(curves);
  }

  std::shared_ptr<ModelRecord> record_;
};

bool has_extension(const std::string& path, const char* ext) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ext;
}

std::vector<std::string> gmsh_errors() {
  std::vector<std::string> log, errors;
  gmsh::logger::get(log);
  for (auto& l : log)
    if (l.rfind("Error", 0) == 0) errors.push_back(l);
  return errors;
}

void check_gmsh_errors(const std::string& path, const char* stage) {
  const auto errors = gmsh_errors();
  if (errors.empty()) return;
  std::string msg = std::string("gmsh reported errors while ") + stage + ":";
  for (size_t i = 0; i < errors.size() && i < 8; ++i) msg += "\n  " + errors[i];
  gmsh::logger::stop();
  fail(path, msg);
}

// Give the current (empty) model the unique name `name` and a clean parser
// state. Mutex held.
//
// Why the detour: gmsh::open names the model after the file's base name (and
// 4.8 has no call to rename it), and gmsh selects models by name, so two
// loads of files with the same base name (the same .geo with different
// parameters, typically) would collide. gmsh::merge keeps the current name
// but also keeps the parser's variables, so a DefineConstant of the second
// load would silently keep the first load's value. Opening an empty .geo
// named `name` first clears the parser and names the model; the real file is
// then merged into it.
void open_named_model(const std::string& path, const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dummy = fs::temp_directory_path(ec) / (name + ".geo");
  if (ec) fail(path, "no temporary directory for gmsh's model name: " + ec.message());
  {
    std::ofstream out(dummy);
    out << "// empty: names a gmsh model (contactmg grid/gmsh_reader.cc)\n";
    if (!out) fail(path, "cannot write the temporary file '" + dummy.string() + "'");
  }
  gmsh::open(dummy.string());
  fs::remove(dummy, ec);
}

// The names a .geo file's DefineConstant[...] statements declare (the
// variable names and their ONELAB `Name "..."`): gmsh ignores a parameter
// value it has no constant for, so a misspelt parameter would silently
// leave the default in place. Files with Include statements may declare
// constants elsewhere: empty optional, no check.
std::optional<std::set<std::string>> declared_geo_constants(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.find("Include") != std::string::npos) return std::nullopt;
  std::set<std::string> names;
  const std::regex block(R"(DefineConstant\s*\[([\s\S]*?)\]\s*;)");
  const std::regex variable(R"(([A-Za-z_][A-Za-z0-9_]*)\s*=\s*\{)"), label(R"re(Name\s*"([^"]+)")re");
  for (auto b = std::sregex_iterator(text.begin(), text.end(), block); b != std::sregex_iterator(); ++b) {
    const std::string body = (*b)[1].str();
    for (const std::regex* r : {&variable, &label})
      for (auto m = std::sregex_iterator(body.begin(), body.end(), *r); m != std::sregex_iterator(); ++m)
        names.insert((*m)[1].str());
  }
  return names;
}

void check_geo_parameters(const std::string& path, const std::map<std::string, double>& parameters) {
  if (parameters.empty() || !has_extension(path, ".geo")) return;
  const auto names = declared_geo_constants(path);
  if (!names) return;
  for (const auto& [k, v] : parameters) {
    if (!names->count(k)) {
      std::string known;
      for (const auto& n : *names) known += (known.empty() ? "" : ", ") + n;
      fail(path, "the parameter '" + k + "' is not a DefineConstant of this file (it has: " +
                     (known.empty() ? std::string("none") : known) + ")");
    }
    if (!std::isfinite(v)) fail(path, "the parameter '" + k + "' is " + std::to_string(v));
  }
}

// Open `path` in a fresh gmsh model and mesh it if it is not a .msh and has no
// top-dimensional elements yet. Mutex held. On error the model is removed.
// The measure (area, volume) of the current model's top-dimensional
// entities, from a trial mesh of uniform size extent/12 that ignores the
// file's point sizes; the file's meshing options are restored and the trial
// mesh cleared. Returns 0 if the trial mesh fails (then no estimate).
double domain_measure(int dim) {
  double x0, y0, z0, x1, y1, z1;
  gmsh::model::getBoundingBox(-1, -1, x0, y0, z0, x1, y1, z1);
  const double extent = std::max({x1 - x0, y1 - y0, z1 - z0});
  if (!(extent > 0) || !std::isfinite(extent)) return 0.0;
  const char* keys[] = {"Mesh.MeshSizeMin", "Mesh.MeshSizeMax", "Mesh.MeshSizeFromPoints", "Mesh.MeshSizeFromCurvature",
                        "Mesh.MeshSizeExtendFromBoundary"};
  double saved[5];
  for (int k = 0; k < 5; ++k) gmsh::option::getNumber(keys[k], saved[k]);
  const double trial[5] = {extent / 12, extent / 12, 0, 0, 0};
  for (int k = 0; k < 5; ++k) gmsh::option::setNumber(keys[k], trial[k]);
  double measure = 0.0;
  try {
    gmsh::model::mesh::generate(dim);
    std::vector<int> types;
    gmsh::model::mesh::getElementTypes(types, dim);
    for (int type : types) {
      std::vector<double> local, weights, jac, det, coord;
      gmsh::model::mesh::getIntegrationPoints(type, "Gauss2", local, weights);
      gmsh::model::mesh::getJacobians(type, local, jac, det, coord);
      const std::size_t nq = weights.size();
      for (std::size_t i = 0; i < det.size(); ++i) measure += weights[i % nq] * std::fabs(det[i]);
    }
  } catch (...) {
    measure = 0.0;
  }
  std::string ignored;
  gmsh::logger::getLastError(ignored);
  gmsh::model::mesh::clear();
  for (int k = 0; k < 5; ++k) gmsh::option::setNumber(keys[k], saved[k]);
  return std::isfinite(measure) ? measure : 0.0;
}

// A lower bound on the cells of a mesh of largest cell size h: no cell
// (simplex, quadrilateral, hexahedron) is larger than h^dim.
double cells_lower_bound(int dim, double measure, double h) { return measure / std::pow(h, dim); }

std::string cells_refusal(double cells, double measure, int dim, long limit, const MeshReadOptions& options) {
  std::ostringstream m;
  m << "mesh size " << options.mesh_size << " on a domain of " << (dim == 2 ? "area " : "volume ") << measure
    << " gives at least " << std::llround(cells) << " cells, more than the " << limit << " allowed";
  return m.str();
}

// The section structure of an ASCII .msh file, checked before gmsh parses
// it: every line that starts with '$' is a tag $Name or $EndName, data
// sections end with their own $End tag before the next begins, and the
// count line after $Nodes / $Elements holds only integers (4 of them in
// format 4, 1 in format 2). gmsh 4.8 corrupts its heap on a stray byte in
// such a header (fuzz/third_party/), so this check makes that refusal
// deterministic; the forked probe below stays as the second line of defence.
// Binary files are not scanned by lines: only their $MeshFormat is checked.
void check_msh_sections(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file");
  auto where = [&](std::size_t line) { return "line " + std::to_string(line) + ": "; };
  auto shown = [](const std::string& line) {
    std::string out;
    for (unsigned char c : line.substr(0, 40)) {
      if (c >= 32 && c < 127) {
        out += static_cast<char>(c);
      } else {
        char hex[8];
        std::snprintf(hex, sizeof hex, "\\x%02x", c);
        out += hex;
      }
    }
    return "'" + out + (line.size() > 40 ? "...'" : "'");
  };
  std::string line;
  std::size_t number = 0;
  auto next = [&] {
    if (!std::getline(in, line)) return false;
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  };
  if (!next() || line != "$MeshFormat")
    fail(path, where(1) + "a .msh file starts with $MeshFormat, not " + shown(line));
  if (!next()) fail(path, where(2) + "the $MeshFormat section has no version line");
  double version = 0;
  int file_type = -1;
  {
    std::istringstream v(line);
    if (!(v >> version >> file_type) || (file_type != 0 && file_type != 1))
      fail(path, where(2) + "expected '<version> <0|1> <data size>' in $MeshFormat, not " + shown(line));
  }
  if (file_type == 1) return;
  static const std::set<std::string> data_sections = {
      "MeshFormat",  "PhysicalNames",   "Entities",           "PartitionedEntities", "Nodes",
      "Elements",    "Periodic",        "GhostElements",      "Parametrizations",    "NodeData",
      "ElementData", "ElementNodeData", "InterpolationScheme"};
  static const std::regex tag_form("\\$(End)?[A-Za-z][A-Za-z0-9_]*");
  std::string open = "MeshFormat";
  std::size_t opened = 1;
  while (next()) {
    if (line.empty() || line[0] != '$') continue;
    const bool known = data_sections.count(open) > 0;
    if (!open.empty() && line == "$End" + open) {
      open.clear();
      continue;
    }
    if (!open.empty() && !known) continue;  // comments and unknown sections: only their end counts
    if (!std::regex_match(line, tag_form))
      fail(path,
           where(number) + "malformed section tag " + shown(line) + " (expected $Name or $EndName alone on the line)");
    if (!open.empty())
      fail(path, where(number) + shown(line) + " inside the $" + open + " section of line " + std::to_string(opened) +
                     " (expected $End" + open + " first)");
    if (line.rfind("$End", 0) == 0) fail(path, where(number) + shown(line) + " closes no open section");
    open = line.substr(1);
    opened = number;
    if (open == "Nodes" || open == "Elements") {
      if (!next()) break;
      std::istringstream counts(line);
      long long value = 0;
      int n = 0;
      while (counts >> value) {
        if (value < 0) n = -100;
        ++n;
      }
      const int expected = version >= 4.05 ? 4 : version >= 4 ? 2 : 1;  // 4.1, 4.0, 2.x
      if (!counts.eof() || n != expected)
        fail(path, where(number) + "the $" + open + " header line must hold " + std::to_string(expected) +
                       " non-negative integers, not " + shown(line));
    }
  }
  if (!open.empty())
    fail(path, "the $" + open + " section of line " + std::to_string(opened) + " has no $End" + open +
                   " (the file is truncated or malformed)");
}

// gmsh 4.8's .msh parser corrupts its heap on some malformed files (a
// stray byte in a $Nodes header: fuzz/third_party/), which would crash the
// whole program instead of giving an input error. A .msh is therefore read
// once in a forked child first; if the child dies of a signal, the file is
// refused here and the parent never parses it. (A well-formed file costs a
// second read; .geo files are meshed by gmsh from its own geometry.) The
// child frees everything and trims the heap, so that glibc's consistency
// checks see the damage there: a best effort, not a proof of a sound parse.
void probe_msh_in_child(const std::string& path) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return;  // no probe possible: read directly
  if (pid == 0) {
    // The child's messages (gmsh's, glibc's on a corrupted heap) would
    // duplicate or confuse the parent's: silence them.
    gmsh::option::setNumber("General.Terminal", 0);
    if (const int null = ::open("/dev/null", O_WRONLY); null >= 0) ::dup2(null, 2);
    // What the parent does with the model afterwards (read it, drop it), so
    // that a corrupted heap shows here: glibc finds it when freeing.
    try {
      gmsh::open(path);
    } catch (...) {
    }
    try {
      std::vector<std::pair<int, int>> entities;
      gmsh::model::getEntities(entities);
      std::vector<std::size_t> tags;
      std::vector<double> coords, parametric;
      gmsh::model::mesh::getNodes(tags, coords, parametric);
      gmsh::model::remove();
      gmsh::clear();
      gmsh::finalize();
    } catch (...) {
    }
    ::malloc_trim(0);  // walks and consolidates the heap: glibc aborts on a corrupted chunk
    std::_Exit(0);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  // The child exits 0 whatever gmsh throws: a signal, or a sanitizer's exit
  // status, means gmsh's parser broke on the file.
  if (WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0))
    fail(path, (WIFSIGNALED(status) ? "gmsh crashed reading the file (signal " + std::to_string(WTERMSIG(status))
                                    : "gmsh failed reading the file (status " + std::to_string(WEXITSTATUS(status))) +
                   "): it is not a valid .msh file (check its $Nodes and $Elements sections)");
}

void open_model(const std::string& path, const MeshReadOptions& options) {
  if (!std::filesystem::exists(path)) fail(path, "file does not exist");
  if (!std::filesystem::is_regular_file(path)) fail(path, "not a regular file");
  check_geo_parameters(path, options.parameters);
  if (!(options.mesh_size >= 0.0) || !std::isfinite(options.mesh_size))
    fail(path, "mesh size " + std::to_string(options.mesh_size) + " (must be finite and >= 0)");
  Session& s = session();
  gmsh::option::setNumber("General.Terminal", options.verbosity > 0 ? 1 : 0);
  // Verbosity >= 1 is needed for errors to reach the logger at all.
  gmsh::option::setNumber("General.Verbosity", options.verbosity > 0 ? options.verbosity : 2);
  gmsh::option::setNumber("Mesh.MeshSizeMax", 1e22);  // gmsh's defaults: undo earlier loads
  gmsh::option::setNumber("Mesh.MeshSizeMin", 0.0);
  // The process id keeps the temporary files of parallel test runs apart.
  const std::string name = "contactmg_" + std::to_string(::getpid()) + "_" + std::to_string(s.counter++);
  const bool msh = has_extension(path, ".msh");
  gmsh::model::add(name);  // empty: open reuses it
  if (!msh) open_named_model(path, name);
  gmsh::onelab::clear();  // else DefineConstant values of earlier loads persist
  for (const auto& [k, v] : options.parameters) gmsh::onelab::setNumber(k, {v});
  gmsh::logger::start();
  try {
    if (msh) {
      check_msh_sections(path);
      probe_msh_in_child(path);
      gmsh::open(path);  // no projector for .msh: the model name does not matter
    } else
      gmsh::merge(path);
    check_gmsh_errors(path, "reading");
    if (!has_extension(path, ".msh")) {
      const int dim = gmsh::model::getDimension();
      std::vector<int> types;
      if (dim >= 0) gmsh::model::mesh::getElementTypes(types, dim);
      if (dim > 0 && types.empty()) {
        if (options.mesh_size > 0.0 && options.max_cells) {
          const long limit = options.max_cells(dim);
          const double measure = domain_measure(dim);
          const double cells = cells_lower_bound(dim, measure, options.mesh_size);
          if (cells > static_cast<double>(limit))
            throw MeshTooLargeError("gmsh reader: '" + path +
                                    "': " + cells_refusal(cells, measure, dim, limit, options));
        }
        if (options.mesh_size > 0.0) {
          gmsh::option::setNumber("Mesh.MeshSizeMax", options.mesh_size);
          gmsh::option::setNumber("Mesh.MeshSizeMin", 0.0);
        }
        gmsh::model::mesh::generate(dim);
        check_gmsh_errors(path, "meshing");
      }
    }
  } catch (const std::runtime_error&) {
    gmsh::logger::stop();
    gmsh::model::remove();
    throw;
  } catch (...) {  // gmsh throws non-std exceptions in some versions
    gmsh::logger::stop();
    gmsh::model::remove();
    fail(
        path, "gmsh failed (" + [] {
          std::string e;
          gmsh::logger::getLastError(e);
          return e;
        }() + ")");
  }
  gmsh::logger::stop();
}

std::string element_name(int gmsh_type) {
  std::string name;
  int dim, order, n_nodes, n_primary;
  std::vector<double> local;
  gmsh::model::mesh::getElementProperties(gmsh_type, name, dim, order, n_nodes, local, n_primary);
  return name + " (gmsh type " + std::to_string(gmsh_type) + ")";
}

int gmsh_type_of(FacetType t) { return t == FacetType::line2 ? 1 : t == FacetType::tri3 ? 2 : 3; }

// Read the current gmsh model into a Mesh. Mutex held.
Mesh read_current_model(const std::string& path) {
  Mesh mesh;
  mesh.source = path;
  int dim = 0;
  for (int d = 3; d >= 1 && dim == 0; --d) {
    std::vector<int> types;
    gmsh::model::mesh::getElementTypes(types, d);
    if (!types.empty()) dim = d;
  }
  if (dim == 0) fail(path, "the model has no elements");
  if (dim == 1) fail(path, "the model has only 1D elements (need a 2D or 3D mesh)");
  mesh.dim = dim;

  // Cells: entities of the top-dimensional physical groups, else all.
  struct Block {
    int material;
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> elements, nodes;  // per type: element tags, node tags
  };
  std::vector<Block> blocks;
  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups, dim);
  std::map<int, int> entity_group;
  for (auto [d, g] : groups) {
    std::string name;
    gmsh::model::getPhysicalName(d, g, name);
    if (!name.empty()) mesh.material_names[name] = g;
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(d, g, entities);
    for (int e : entities) {
      if (auto [it, fresh] = entity_group.emplace(e, g); !fresh)
        fail(path, "entity (" + std::to_string(dim) + ", " + std::to_string(e) +
                       ") is in two physical groups of the top dimension (" + std::to_string(it->second) + " and " +
                       std::to_string(g) + "): its material would be ambiguous");
      Block b{g, {}, {}, {}};
      gmsh::model::mesh::getElements(b.types, b.elements, b.nodes, dim, e);
      blocks.push_back(std::move(b));
    }
  }
  if (groups.empty()) {
    Block b{0, {}, {}, {}};
    gmsh::model::mesh::getElements(b.types, b.elements, b.nodes, dim, -1);
    blocks.push_back(std::move(b));
  }
  std::set<int> types_found;
  for (const Block& b : blocks)
    for (size_t i = 0; i < b.types.size(); ++i)
      if (!b.nodes[i].empty()) types_found.insert(b.types[i]);
  if (types_found.empty()) fail(path, "no cells in the physical groups of dimension " + std::to_string(dim));
  std::string found;
  for (int t : types_found) found += (found.empty() ? "" : ", ") + element_name(t);
  if (types_found.size() > 1) fail(path, "mixed element types (" + found + "): one cell type per mesh");
  const int ctype = *types_found.begin();
  if (dim == 2 && ctype == 2)
    mesh.cell_type = CellType::tri3;
  else if (dim == 2 && ctype == 3)
    mesh.cell_type = CellType::quad4;
  else if (dim == 3 && ctype == 4)
    mesh.cell_type = CellType::tet4;
  else if (dim == 3 && ctype == 5)
    mesh.cell_type = CellType::hex8;
  else
    fail(path, "unsupported element type " + found + " (supported: tri3, quad4, tet4, hex8)");

  // Node tags -> compact indices (only nodes used by cells, ascending tag).
  std::vector<std::size_t> tags;
  std::vector<double> coords, par;
  gmsh::model::mesh::getNodes(tags, coords, par, -1, -1, false, false);
  const std::size_t max_tag = tags.empty() ? 0 : *std::max_element(tags.begin(), tags.end());
  std::unordered_map<std::size_t, int> sparse_slot;
  std::vector<int> dense_slot;
  const bool dense = max_tag <= 4 * tags.size() + 1024;
  if (dense) dense_slot.assign(max_tag + 1, -1);
  for (size_t i = 0; i < tags.size(); ++i)
    if (dense)
      dense_slot[tags[i]] = int(i);
    else
      sparse_slot[tags[i]] = int(i);
  auto slot_of = [&](std::size_t tag) -> int {
    if (dense) return tag <= max_tag ? dense_slot[tag] : -1;
    auto it = sparse_slot.find(tag);
    return it == sparse_slot.end() ? -1 : it->second;
  };
  std::vector<char> used(tags.size(), 0);
  for (const Block& b : blocks)
    for (size_t i = 0; i < b.types.size(); ++i)
      for (size_t k = 0; k < b.nodes[i].size(); ++k) {
        const int s = slot_of(b.nodes[i][k]);
        if (s < 0) {
          const size_t npe = b.nodes[i].size() / std::max<size_t>(b.elements[i].size(), 1);
          fail(path, "element " + std::to_string(b.elements[i][k / npe]) + " refers to the unknown node " +
                         std::to_string(b.nodes[i][k]));
        }
        used[s] = 1;
      }
  std::vector<int> order;  // slots of used nodes by ascending tag
  for (size_t i = 0; i < tags.size(); ++i)
    if (used[i]) order.push_back(int(i));
  std::sort(order.begin(), order.end(), [&](int a, int b) { return tags[a] < tags[b]; });
  std::vector<int> index(tags.size(), -1);
  mesh.nodes.resize(order.size());
  mesh.node_file_tag.resize(order.size());
  for (size_t k = 0; k < order.size(); ++k) {
    index[order[k]] = int(k);
    mesh.node_file_tag[k] = tags[order[k]];
    for (int j = 0; j < 3; ++j) mesh.nodes[k][j] = coords[3 * size_t(order[k]) + j];
  }
  for (const Block& b : blocks)
    for (size_t i = 0; i < b.types.size(); ++i) {
      for (std::size_t t : b.nodes[i]) mesh.cells.push_back(index[slot_of(t)]);
      mesh.cell_file_tag.insert(mesh.cell_file_tag.end(), b.elements[i].begin(), b.elements[i].end());
      const size_t n = b.nodes[i].size() / nodes_per_cell(mesh.cell_type);
      mesh.cell_material.insert(mesh.cell_material.end(), n, b.material);
    }

  for (int low = 0; low < dim - 1; ++low) {
    gmsh::model::getPhysicalGroups(groups, low);
    for (auto [d, g] : groups) {
      std::string name;
      gmsh::model::getPhysicalName(d, g, name);
      if (!name.empty()) mesh.lower_dimensional_names[name] = d;
    }
  }

  // Facets: elements of the (dim-1)-dimensional physical groups.
  const FacetType ft = facet_type(mesh.cell_type);
  const int npf = nodes_per_facet(ft);
  gmsh::model::getPhysicalGroups(groups, dim - 1);
  for (auto [d, g] : groups) {
    std::string name;
    gmsh::model::getPhysicalName(d, g, name);
    if (!name.empty()) mesh.boundary_names[name] = g;
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(d, g, entities);
    for (int e : entities) {
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> etags, ntags;
      gmsh::model::mesh::getElements(types, etags, ntags, d, e);
      for (size_t i = 0; i < types.size(); ++i) {
        if (ntags[i].empty()) continue;
        if (types[i] != gmsh_type_of(ft))
          fail(path, "boundary group '" + name + "' (" + std::to_string(g) + ") has elements of type " +
                         element_name(types[i]) + ", expected " + grid::name(ft));
        for (size_t f = 0; f * npf < ntags[i].size(); ++f) {
          int v[4];
          bool inside = true;  // facets off the cells read (other volumes) are skipped
          for (int k = 0; k < npf; ++k) {
            const int s = slot_of(ntags[i][f * npf + k]);
            v[k] = s < 0 ? -1 : index[s];
            inside = inside && v[k] >= 0;
          }
          if (!inside) continue;
          mesh.facets.insert(mesh.facets.end(), v, v + npf);
          mesh.facet_tag.push_back(g);
          mesh.facet_entity.push_back({d, e});
          mesh.facet_file_tag.push_back(etags[i][f]);
        }
      }
    }
  }
  return mesh;
}

}  // namespace

LoadedMesh load_mesh(const std::string& path, const MeshReadOptions& options) {
  std::lock_guard lock(gmsh_mutex());
  open_model(path, options);
  LoadedMesh out;
  try {
    out.mesh = read_current_model(path);
  } catch (...) {
    gmsh::model::remove();
    throw;
  }
  std::string name;
  gmsh::model::getCurrent(name);
  if (has_extension(path, ".msh")) {
    gmsh::model::remove();  // discrete entities only: nothing to project onto
  } else {
    gmsh::model::mesh::clear();  // projection needs the CAD only
    std::ostringstream sig;
    sig << std::filesystem::weakly_canonical(path).string();
    for (const auto& [k, v] : options.parameters) sig << '|' << k << '=' << v;
    Session& s = session();
    std::shared_ptr<ModelRecord> record = s.models[sig.str()].lock();
    if (record) {
      gmsh::model::remove();  // same CAD already loaded: share it
    } else {
      record = std::make_shared<ModelRecord>();
      record->name = name;
      record->path = path;
      record->signature = sig.str();
      s.models[sig.str()] = record;
    }
    out.projector = std::make_unique<GmshProjector>(record);
  }
  orient_cells_counterclockwise(out.mesh);
  validate_mesh(out.mesh);
  orient_facets_outward(out.mesh);
  return out;
}

SurfaceTriangles read_surface_triangles(const std::string& path, const MeshReadOptions& options) {
  std::lock_guard lock(gmsh_mutex());
  open_model(path, options);
  SurfaceTriangles out;
  try {
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> etags, ntags;
    gmsh::model::mesh::getElements(types, etags, ntags, 2, -1);
    std::vector<std::size_t> triangle_nodes;
    for (std::size_t i = 0; i < types.size(); ++i) {
      if (types[i] != 2)
        fail(path, "the surface has " + element_name(types[i]) + " elements: only 3-node triangles are supported");
      triangle_nodes.insert(triangle_nodes.end(), ntags[i].begin(), ntags[i].end());
    }
    if (triangle_nodes.empty()) fail(path, "no triangles: not a surface mesh (2D elements)");
    std::vector<std::size_t> tags;
    std::vector<double> coords, par;
    gmsh::model::mesh::getNodes(tags, coords, par, -1, -1, false, false);
    std::unordered_map<std::size_t, std::size_t> where;  // gmsh tag -> position in tags
    for (std::size_t i = 0; i < tags.size(); ++i) where[tags[i]] = i;
    std::vector<std::size_t> used(triangle_nodes);
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    std::unordered_map<std::size_t, int> index;
    for (std::size_t tag : used) {
      const auto it = where.find(tag);
      if (it == where.end()) fail(path, "a triangle refers to node " + std::to_string(tag) + ", which does not exist");
      index[tag] = static_cast<int>(out.points.size());
      out.points.push_back({coords[3 * it->second], coords[3 * it->second + 1], coords[3 * it->second + 2]});
      out.file_tags.push_back(tag);
    }
    for (std::size_t k = 0; k + 2 < triangle_nodes.size(); k += 3)
      out.triangles.push_back({index[triangle_nodes[k]], index[triangle_nodes[k + 1]], index[triangle_nodes[k + 2]]});
  } catch (...) {
    gmsh::model::remove();
    throw;
  }
  gmsh::model::remove();
  return out;
}

void convert_to_msh(const std::string& input, const std::string& output, const MeshReadOptions& options) {
  std::lock_guard lock(gmsh_mutex());
  open_model(input, options);
  gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
  gmsh::option::setNumber("Mesh.Binary", 0);
  gmsh::logger::start();
  gmsh::write(output);
  const auto errors = gmsh_errors();
  gmsh::logger::stop();
  gmsh::model::remove();
  if (!errors.empty()) fail(input, "writing '" + output + "' failed: " + errors.front());
}

}  // namespace cmg::grid
