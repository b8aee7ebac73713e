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

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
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

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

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
  const bool q = options.quick;
  // The fixed set. Sizes: quick runs in well under a minute; the full set
  // reaches about 1e6 dofs in 3D (hertz_sphere level 3: 0.88e6, cube level 4:
  // 0.82e6, sphere on block level 3: 1.05e6).
  std::vector<BenchCase> cases = {
      {"membrane_obstacle_tnnmg", "membrane_obstacle.toml", {fmt::format("mesh.levels={}", q ? 4 : 8)}},
      {"membrane_obstacle_tnnmg_nested",
       "membrane_obstacle.toml",
       {fmt::format("mesh.levels={}", q ? 4 : 8), "solver.nested=true", "solver.levels=all"}},
      {"hertz_cylinder_tnnmg", "hertz_cylinder.toml", {fmt::format("mesh.levels={}", q ? 2 : 5)}},
      {"hertz_sphere_tnnmg",
       "hertz_sphere.toml",
       {fmt::format("mesh.levels={}", q ? 1 : 3), "solver.compare_linear=true"}},
      {"indentation_tnnmg", "indentation.toml", {fmt::format("mesh.levels={}", q ? 1 : 3)}},
      {"hertz_two_cylinders_mortar_tnnmg", "hertz_two_cylinders.toml", {fmt::format("mesh.levels={}", q ? 2 : 5)}},
      {"hertz_sphere_on_block_mortar_tnnmg", "hertz_sphere_on_block.toml", {fmt::format("mesh.levels={}", q ? 1 : 3)}},
      {"cube_tet4_mg_cg", "cube.toml", {fmt::format("mesh.levels={}", q ? 2 : 4)}},
      {"cube_hex8_mg_cg", "cube_hex.toml", {fmt::format("mesh.levels={}", q ? 2 : 4)}},
  };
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
  report["quick"] = q;
  report["cases"] = Json::array();
  int exit_status = 0;  // the most severe of the cases': 3 > 2 > 1 > 0
  for (const auto& c : cases) {
    std::string cmd = quote(exe) + " run " + quote((fs::path(data) / c.file).string()) + " --quiet --json " +
                      quote((work / (c.name + ".json")).string()) + " --set output.write=false";
    for (const auto& s : c.sets) cmd += " --set " + quote(s);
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
