#include "apps/checkpoint.hh"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "apps/output_paths.hh"
#include "apps/parameters.hh"

namespace cmg::apps {
namespace {

constexpr const char* kMagic = "contactmg-checkpoint 1";

std::string hex(double v) { return fmt::format("{:a}", v); }

// Line-by-line reading with the file and line in every error.
class CheckpointReader {
 public:
  explicit CheckpointReader(std::string file) : file_(std::move(file)), in_(file_) {
    if (!in_) throw InputError(fmt::format("{}: cannot open the checkpoint (no restart state here)", file_));
  }
  std::string line() {
    std::string s;
    if (!std::getline(in_, s)) fail("unexpected end of file");
    ++line_;
    return s;
  }
  // "key value..." → the values after the expected key.
  std::istringstream keyed(const std::string& key) {
    std::string s = line();
    std::istringstream is(s);
    std::string k;
    is >> k;
    if (k != key) fail(fmt::format("expected '{}', found '{}'", key, s.substr(0, 60)));
    return is;
  }
  double number(std::istream& is) {
    std::string w;
    if (!(is >> w)) fail("missing number");
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0' || !std::isfinite(v)) fail(fmt::format("'{}' is not a finite number", w));
    return v;
  }
  long integer(std::istream& is) {
    const double v = number(is);
    if (v != std::floor(v) || v < 0 || v > 1e12) fail(fmt::format("'{}' is not a count", v));
    return static_cast<long>(v);
  }
  double keyed_number(const std::string& key) {
    auto is = keyed(key);
    return number(is);
  }
  long keyed_count(const std::string& key) {
    auto is = keyed(key);
    return integer(is);
  }
  // n values, one per line.
  solver::Vector values(long n) {
    solver::Vector v(n);
    for (long i = 0; i < n; ++i) {
      std::istringstream is(line());
      v[i] = number(is);
    }
    return v;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("{}:{}: malformed checkpoint: {}", file_, line_, what));
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::ifstream in_;
  int line_ = 0;
};

// The configuration without its comments (which say, e.g., which keys
// were overridden on the command line: the values are what must match).
std::vector<std::string> setting_lines(const std::string& config_text) {
  std::vector<std::string> lines;
  std::istringstream in(config_text);
  std::string section;
  for (std::string l; std::getline(in, l);)
    if (!l.empty() && l[0] == '[') {
      section = l;
      lines.push_back(section + " " + l);  // "[load] steps = 10": the key is in every line
    } else if (!l.empty() && l[0] != '#') {
      // and without the trailing "# file:N" / "# --set" / "# default" of each setting
      const auto c = l.rfind(" # ");
      if (c != std::string::npos && (l.compare(c + 3, 5, "file:") == 0 || l.compare(c + 3, 5, "--set") == 0 ||
                                     l.compare(c + 3, 7, "default") == 0)) {
        l.erase(c);
        while (!l.empty() && l.back() == ' ') l.pop_back();
      }
      lines.push_back(section + " " + l);  // "[load] steps = 10": the key is in every line
    }
  return lines;
}

}  // namespace

std::string checkpoint_file(const std::string& dir, int level) {
  return fmt::format("{}/level{}.checkpoint", dir.empty() ? "." : dir, level);
}

void write_checkpoint(const std::string& dir, int level, const std::string& config_text,
                      const contact::LoadPathState& s) {
  std::string t = fmt::format("{}\nlevel {}\ndofs {}\ndone {}\nincrement {}\nradius {}\nsteps {}\n", kMagic, level,
                              s.u.size(), hex(s.done), hex(s.increment), hex(s.radius), s.steps.size());
  for (const auto& r : s.steps)
    t += fmt::format("step {} {} {} {} {} {} {} {} {} {} {} {}\n", hex(r.load), r.outer_iterations, r.inner_iterations,
                     r.rejected, r.halvings_before, hex(r.energy), hex(r.infeasibility), hex(r.radius),
                     hex(r.contact_force[0]), hex(r.contact_force[1]), hex(r.contact_force[2]), r.active_nodes);
  const std::vector<std::string> lines = setting_lines(config_text);
  t += fmt::format("config {}\n", lines.size());
  for (const auto& l : lines) t += l + '\n';
  t += "u\n";
  for (long i = 0; i < s.u.size(); ++i) t += hex(s.u[i]) + '\n';
  t += fmt::format("previous {} {}\n", hex(s.previous_done), s.previous_u.size());
  for (long i = 0; i < s.previous_u.size(); ++i) t += hex(s.previous_u[i]) + '\n';
  t += "end\n";
  write_text_file(checkpoint_file(dir, level), t);
}

namespace {

contact::LoadStepResult read_step(CheckpointReader& r) {
  auto is = r.keyed("step");
  contact::LoadStepResult st;
  st.load = r.number(is);
  st.outer_iterations = static_cast<int>(r.integer(is));
  st.inner_iterations = static_cast<int>(r.integer(is));
  st.rejected = static_cast<int>(r.integer(is));
  st.halvings_before = static_cast<int>(r.integer(is));
  st.energy = r.number(is);
  st.infeasibility = r.number(is);
  st.radius = r.number(is);
  for (int i = 0; i < 3; ++i) st.contact_force[i] = r.number(is);
  st.active_nodes = static_cast<int>(r.integer(is));
  return st;
}

// The stored configuration against this run's: the first differing setting.
void check_configuration(CheckpointReader& r, const std::string& config_text) {
  const long n_config = r.keyed_count("config");
  const std::vector<std::string> mine = setting_lines(config_text);
  for (long k = 0; k < n_config; ++k) {
    const std::string l = r.line();
    const std::string here = k < static_cast<long>(mine.size()) ? mine[k] : "(nothing)";
    if (l != here)
      throw InputError(fmt::format(
          "{}: the checkpoint belongs to another configuration: it has '{}' where this run has '{}' (restart "
          "with the parameter file and --set overrides of the run that wrote it)",
          r.file(), l, here));
  }
  if (static_cast<long>(mine.size()) != n_config)
    throw InputError(
        fmt::format("{}: the checkpoint belongs to another configuration: this run's has {} lines, "
                    "the checkpoint's {}",
                    r.file(), mine.size(), n_config));
}

}  // namespace

contact::LoadPathState read_checkpoint(const std::string& dir, int level, const std::string& config_text, long dofs) {
  CheckpointReader r(checkpoint_file(dir, level));
  if (r.line() != kMagic) r.fail(fmt::format("the first line is not '{}'", kMagic));
  if (r.keyed_count("level") != level) r.fail(fmt::format("the checkpoint is not of level {}", level));
  const long n = r.keyed_count("dofs");
  contact::LoadPathState s;
  s.done = r.keyed_number("done");
  s.increment = r.keyed_number("increment");
  s.radius = r.keyed_number("radius");
  if (!(s.done > 0.0 && s.done <= 1.0) || !(s.increment > 0.0) || !(s.radius > 0.0))
    r.fail(fmt::format("load {:g}, increment {:g} and radius {:g} must be in (0, 1], > 0, > 0", s.done, s.increment,
                       s.radius));
  const long n_steps = r.keyed_count("steps");
  for (long k = 0; k < n_steps; ++k) s.steps.push_back(read_step(r));
  check_configuration(r, config_text);
  if (n != dofs)
    throw InputError(fmt::format("{}: the checkpoint has {} dofs, level {} of this run {} (another mesh)", r.file(), n,
                                 level, dofs));
  if (r.line() != "u") r.fail("expected 'u'");
  s.u = r.values(n);
  {
    auto is = r.keyed("previous");  // the state before (the predictor's secant)
    s.previous_done = r.number(is);
    const long m = r.integer(is);
    if (m != 0 && m != n) r.fail(fmt::format("the previous state has {} values, not 0 or {}", m, n));
    s.previous_u = r.values(m);
  }
  if (r.line() != "end") r.fail("expected 'end' after the state (a truncated or padded file)");
  return s;
}

}  // namespace cmg::apps
