#include "apps/output_paths.hh"

#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "apps/parameters.hh"

namespace cmg::apps {

namespace fs = std::filesystem;

namespace {

/// Whether `directory` exists and may be written into, or could be created:
/// its nearest existing ancestor is a writable directory. Creates nothing
/// (an input error must leave nothing behind).
void check_creatable_directory(const fs::path& directory, const std::string& what, const std::string& shown) {
  std::error_code ec;
  fs::path p = directory.empty() ? fs::path(".") : directory;
  while (!fs::exists(p, ec)) {
    if (!p.has_parent_path() || p.parent_path() == p) {
      p = ".";
      break;
    }
    p = p.parent_path();
  }
  if (!fs::is_directory(p, ec))
    throw InputError(fmt::format("{} '{}': '{}' is a file, not a directory", what, shown, p.string()));
  if (::access(p.c_str(), W_OK) != 0)
    throw InputError(fmt::format("{} '{}': the directory '{}' is not writable", what, shown, p.string()));
}

}  // namespace

void check_output_directory(const std::string& directory, const std::string& what) {
  check_creatable_directory(directory, what, directory);
}

void check_output_file(const std::string& file, const std::string& what) {
  std::error_code ec;
  if (fs::is_directory(file, ec)) throw InputError(fmt::format("{} '{}' is a directory, not a file", what, file));
  if (fs::exists(file, ec) && ::access(file.c_str(), W_OK) != 0)
    throw InputError(fmt::format("{} '{}' is not writable", what, file));
  check_creatable_directory(fs::path(file).parent_path(), what, file);
}

void write_text_file(const std::string& file, const std::string& text) {
  const fs::path parent = fs::path(file).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  std::ofstream out(file);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write '" + file + "'");
}

}  // namespace cmg::apps
