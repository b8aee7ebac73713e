#include "apps/output_set.hh"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "apps/output_paths.hh"

namespace cmg::apps {

namespace fs = std::filesystem;

namespace {

/// The process id inside a run id ("DATE-PID-RANDOM"), or -1 if `s` is not one.
long pid_of_run_id(const std::string& s) {
  const auto a = s.find('-'), b = s.rfind('-');
  if (a == std::string::npos || a == b || s.size() < 18 || s[8] != 'T' || s[a - 1] != 'Z') return -1;
  const std::string pid = s.substr(a + 1, b - a - 1), rnd = s.substr(b + 1);
  if (pid.empty() || rnd.size() != 8) return -1;
  if (!std::all_of(pid.begin(), pid.end(), ::isdigit) || !std::all_of(rnd.begin(), rnd.end(), ::isxdigit)) return -1;
  return std::stol(pid);
}

/// Points `link` at `target` atomically: a new symlink renamed over it.
void replace_link(const fs::path& link, const std::string& target, const std::string& run_id) {
  const fs::path tmp = link.parent_path() / fmt::format(".{}.link-{}", link.filename().string(), run_id);
  ::unlink(tmp.c_str());
  if (::symlink(target.c_str(), tmp.c_str()) != 0 || ::rename(tmp.c_str(), link.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(fmt::format("cannot publish '{}': {}", link.string(), why));
  }
}

}  // namespace

std::string make_run_id() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char date[32];
  std::strftime(date, sizeof date, "%Y%m%dT%H%M%SZ", &utc);
  std::random_device rd;
  return fmt::format("{}-{}-{:08x}", date, static_cast<long>(::getpid()), rd());
}

OutputSet::OutputSet(std::string directory, std::string name, std::string run_id)
    : directory_(std::move(directory)), name_(std::move(name)), run_id_(std::move(run_id)) {
  folder_ = (fs::path(directory_) / fmt::format(".{}.{}", name_, run_id_)).string();
  fs::create_directories(directory_);
  fs::create_directory(folder_);
}

OutputSet::~OutputSet() {
  if (published_) return;
  std::error_code ec;
  fs::remove_all(folder_, ec);
}

void OutputSet::add(const std::string& file_name) {
  if (std::find(files_.begin(), files_.end(), file_name) == files_.end()) files_.push_back(file_name);
}

void OutputSet::publish() {
  const fs::path dir(directory_);
  const std::string current = fmt::format(".{}.current", name_);
  // 1. The new set on disk before anything points at it.
  for (const auto& f : files_) sync_path((fs::path(folder_) / f).string());
  sync_path(folder_);
  // 2. The stable links (unchanged for a set of the same files). A new link
  // points through the old pointer: until the switch it shows nothing or the
  // old set's file of that name.
  for (const auto& f : files_) {
    const fs::path link = dir / f;
    const std::string target = current + "/" + f;
    std::error_code ec;
    if (fs::is_symlink(link, ec) && fs::read_symlink(link, ec) == target) continue;
    if (fs::is_directory(fs::symlink_status(link, ec)))
      throw std::runtime_error(fmt::format("cannot publish '{}': it is a directory", link.string()));
    replace_link(link, target, run_id_);
  }
  sync_path(directory_);
  // 3. The switch: one rename(2).
  replace_link(dir / current, fmt::format(".{}.{}", name_, run_id_), run_id_);
  sync_path(directory_);
  published_ = true;
  // 4. Tidying (a kill here leaves only unreferenced leftovers, removed by
  // the next run): links to files the new set does not have, then the
  // folders of earlier runs and of killed ones (their process is gone).
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const fs::path p = entry.path();
    const std::string file = p.filename().string();
    if (entry.is_symlink(ec)) {
      const std::string target = fs::read_symlink(p, ec).string();
      if (target.rfind(current + "/", 0) == 0 && std::find(files_.begin(), files_.end(), file) == files_.end())
        fs::remove(p, ec);
      continue;
    }
    const std::string prefix = "." + name_ + ".";
    if (file.rfind(prefix, 0) != 0 || !entry.is_directory(ec)) continue;
    const std::string id = file.substr(prefix.size());
    const long pid = pid_of_run_id(id);
    if (pid < 0 || id == run_id_) continue;
    const bool running_elsewhere = pid != ::getpid() && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
    if (!running_elsewhere) fs::remove_all(p, ec);
  }
}

}  // namespace cmg::apps
