#include <fmt/format.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "apps/compare_command.hh"
#include "apps/json.hh"
#include "apps/output_paths.hh"

namespace cmg::apps {
namespace {

namespace fs = std::filesystem;

struct BenchCase {
  std::string name, file;
  std::vector<std::string> sets;
};

std::string slurp(const std::string& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Which BLAS the dynamic linker resolves (Debian alternatives).
std::string blas_in_use() {
  std::error_code ec;
  for (const char* p : {"/etc/alternatives/libblas.so.3-x86_64-linux-gnu", "/etc/alternatives/libblas.so.3"}) {
    const auto target = fs::read_symlink(p, ec);
    if (!ec) return target.string();
  }
  return "unknown";
}

/// STREAM triad a = b + s c on arrays far larger than the caches: the
/// bytes a bandwidth-bound kernel can move per second on this machine (best
/// of five; STREAM's count, 3 arrays of 8-byte words, no write-allocate).
double triad_bytes_per_second() {
  const std::size_t n = std::size_t(1) << 24;  // 3 × 128 MB
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  double best = 1e30;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    const double s = 0.5 + rep;
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    b[rep] = a[n - 1 - rep];  // keep the loop from being elided
  }
  return 3.0 * 8.0 * static_cast<double>(n) / best;
}

/// The finest level's figures in finest-level matvecs (the unit that
/// survives a noisy machine; the whole run without `time_kernels`, the
/// timing of the kernels for the report) and the matvec and the forward
/// block Gauß–Seidel sweep against the bandwidth limit: the bytes either
/// must move (CSR values and indices, two vectors: x read, y written, or b
/// read, x updated) at the triad rate, over the measured time.
std::string matvec_figures(const Json& report, const Json& l, double triad) {
  const Json& t = l.at("time");
  const double mv = t.at("matvec").number();
  if (!(mv > 0)) return "";
  const double dofs = l.at("dofs").number();
  const double bytes = l.has("matrix_memory_bytes") ? l.at("matrix_memory_bytes").number() + 16.0 * dofs : 0.0;
  const double limit = bytes / triad;
  const double sweep = t.has("sweep") ? t.at("sweep").number() : 0.0;
  const double kernels = report.has("time_kernels") ? report.at("time_kernels").number() : 0.0;
  std::string s = fmt::format(
      "      whole run {:.0f} matvecs (assembly {:.1f}, setup {:.1f}, solve {:.1f} on the finest level); "
      "matvec {:.2f} ms = {:.2f} x the bandwidth limit",
      (report.at("time_total").number() - kernels) / mv, t.at("assembly").number() / mv, t.at("setup").number() / mv,
      t.at("solve").number() / mv, 1e3 * mv, mv / limit);
  if (sweep > 0) s += fmt::format(", sweep {:.2f} ms = {:.2f} x", 1e3 * sweep, sweep / limit);
  return s;
}

/// The fixed set (`quick`: a small version of each case).
std::vector<BenchCase> bench_cases(bool quick) {
  // Sizes: quick runs in well under a minute; the full set
  // reaches about 1e6 dofs in 3D (hertz_sphere level 3: 0.88e6, cube level 4:
  // 0.82e6, sphere on block level 3: 1.05e6).
  // The membrane with an exact solution at 1.4e6 nodes (level 8) is the
  // performance issue's 2D case: nested iteration to discretization accuracy.
  // hertz_sphere_uniform at mesh.size 0.5, level 4 (1.2e6 dofs) its 3D case,
  // TNNMG beside pdas-mg.
  return {
      {"membrane_exact_nested_discretization",
       "membrane_exact.toml",
       {fmt::format("mesh.levels={}", quick ? 4 : 8), "solver.nested=true", "solver.levels=all",
        "solver.tolerance=discretization"}},
      {"hertz_sphere_uniform_tnnmg_nested",
       "hertz_sphere_uniform.toml",
       {"mesh.size=0.5", fmt::format("mesh.levels={}", quick ? 1 : 4), "solver.nested=true", "solver.levels=all"}},
      {"hertz_sphere_uniform_pdas_mg_nested",
       "hertz_sphere_uniform.toml",
       {"mesh.size=0.5", fmt::format("mesh.levels={}", quick ? 1 : 4), "solver.nested=true", "solver.levels=all",
        "solver.type=pdas-mg"}},
      {"membrane_obstacle_tnnmg", "membrane_obstacle.toml", {fmt::format("mesh.levels={}", quick ? 4 : 8)}},
      {"membrane_obstacle_tnnmg_nested",
       "membrane_obstacle.toml",
       {fmt::format("mesh.levels={}", quick ? 4 : 8), "solver.nested=true", "solver.levels=all"}},
      {"hertz_cylinder_tnnmg", "hertz_cylinder.toml", {fmt::format("mesh.levels={}", quick ? 2 : 5)}},
      {"hertz_sphere_tnnmg",
       "hertz_sphere.toml",
       {fmt::format("mesh.levels={}", quick ? 1 : 3), "solver.compare_linear=true"}},
      {"indentation_tnnmg", "indentation.toml", {fmt::format("mesh.levels={}", quick ? 1 : 3)}},
      {"hertz_two_cylinders_mortar_tnnmg", "hertz_two_cylinders.toml", {fmt::format("mesh.levels={}", quick ? 2 : 5)}},
      {"hertz_sphere_on_block_mortar_tnnmg",
       "hertz_sphere_on_block.toml",
       {fmt::format("mesh.levels={}", quick ? 1 : 3)}},
      {"cube_tet4_mg_cg", "cube.toml", {fmt::format("mesh.levels={}", quick ? 2 : 4)}},
      {"cube_hex8_mg_cg", "cube_hex.toml", {fmt::format("mesh.levels={}", quick ? 2 : 4)}},
  };
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

int bench_command(const BenchOptions& options, const char* self) {
  char buf[4096];
  const ssize_t len = readlink("/proc/self/exe", buf, sizeof buf - 1);
  const std::string exe = !options.executable.empty() ? options.executable
                          : len > 0                   ? std::string(buf, static_cast<std::size_t>(len))
                                                      : std::string(self);
  std::string data = options.data_directory;
#ifdef CONTACTMG_DATA_DIR_DEFAULT
  if (data.empty()) data = CONTACTMG_DATA_DIR_DEFAULT;
#endif
  if (data.empty()) data = "data";
  const std::vector<BenchCase> cases = bench_cases(options.quick);
  const fs::path out_file = options.output_file;
  check_output_file(out_file.string(), "--output");
  const fs::path work = out_file.parent_path().empty() ? fs::path("bench_runs") : out_file.parent_path() / "bench_runs";
  fs::create_directories(work);

  Json report = Json::object();
  struct utsname u {};
  uname(&u);
  Json& m = report["machine"];
  m["system"] = fmt::format("{} {} {}", u.sysname, u.release, u.machine);
  m["host"] = std::string(u.nodename);
  m["cpu"] = cpu_model();
  m["cores"] = static_cast<long>(sysconf(_SC_NPROCESSORS_ONLN));
  m["blas"] = blas_in_use();
  const double triad = triad_bytes_per_second();
  m["stream_triad_bytes_per_second"] = triad;
  std::printf("bench: %s, %ld cores, STREAM triad %.2f GB/s\n", m.at("cpu").string().c_str(),
              static_cast<long>(m.at("cores").number()), triad / 1e9);
  report["quick"] = options.quick;
  report["overrides"] = Json::array();
  for (const auto& s : options.overrides) report["overrides"].push_back(s);
  report["cases"] = Json::array();
  int exit_status = 0;  // the most severe of the cases': 3 > 2 > 1 > 0
  for (const auto& c : cases) {
    std::string cmd = quote(exe) + " run " + quote((fs::path(data) / c.file).string()) + " --quiet --json " +
                      quote((work / (c.name + ".json")).string()) + " --set output.write=false";
    for (const auto& s : c.sets) cmd += " --set " + quote(s);
    for (const auto& s : options.overrides) cmd += " --set " + quote(s);
    cmd += " > " + quote((work / (c.name + ".log")).string()) + " 2>&1";
    const auto t0 = std::chrono::steady_clock::now();
    const int status = std::system(cmd.c_str());
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 99;
    Json entry = Json::object();
    entry["name"] = c.name;
    entry["parameters"] = c.file;
    entry["status"] = code;
    entry["wall_seconds"] = wall;
    try {
      entry["report"] = Json::parse(slurp((work / (c.name + ".json")).string()));
      const Json& l = entry.at("report").at("levels").at(entry.at("report").at("levels").size() - 1);
      std::string extra;
      if (l.has("time_mortar")) {
        // The mortar share of the whole solve (setup + iterations).
        const double total = l.at("time").at("setup").number() + l.at("time").at("solve").number();
        extra = fmt::format("  mortar {:.3f} s = {:.1f} %", l.at("time_mortar").number(),
                            100 * l.at("time_mortar").number() / total);
      }
      std::printf("bench: %-36s %9.0f dofs  %3.0f iterations  solve %8.3f s%s  (%s, %.1f s wall)\n", c.name.c_str(),
                  l.at("dofs").number(), l.at("iterations").number(), l.at("time").at("solve").number(), extra.c_str(),
                  code == 0 ? "ok" : "FAILED", wall);
      const std::string figures = matvec_figures(entry.at("report"), l, triad);
      if (!figures.empty()) std::printf("%s\n", figures.c_str());
    } catch (const std::exception&) {
      std::printf("bench: %-32s FAILED (status %d, no report)\n", c.name.c_str(), code);
    }
    const int rank = code == 0 ? 0 : code == 1 ? 1 : code == 2 ? 2 : 3;
    exit_status = std::max(exit_status, rank);
    report["cases"].push_back(std::move(entry));
  }
  write_text_file(out_file.string(), report.dump());
  std::printf("bench: wrote %s\n", out_file.c_str());
  return exit_status;
}

}  // namespace cmg::apps
