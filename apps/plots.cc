#include "apps/plots.hh"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace cmg::apps {

namespace fs = std::filesystem;

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string scripts_directory() {
#ifdef CONTACTMG_SCRIPTS_DIR
  if (fs::exists(fs::path(CONTACTMG_SCRIPTS_DIR) / "plot_compare.py")) return CONTACTMG_SCRIPTS_DIR;
#endif
  return "scripts";
}

bool run_plot_script(const std::string& script, const std::vector<std::string>& args, const std::string& who) {
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string cmd = python + " " + shell_quote((fs::path(scripts_directory()) / script).string());
  for (const auto& a : args) cmd += " " + shell_quote(a);
  const int status = std::system(cmd.c_str());
  if (status != 0) std::fprintf(stderr, "%s: plotting failed (is python3-matplotlib installed?)\n", who.c_str());
  return status == 0;
}

bool plot_load_steps(const std::string& folder, const std::string& csv, const std::string& png) {
  return run_plot_script("plot_load_steps.py", {(fs::path(folder) / csv).string(), (fs::path(folder) / png).string()},
                         "contactmg run");
}

}  // namespace cmg::apps
