#include "apps/output_paths.hh"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "apps/parameters.hh"

namespace cmg::apps {

namespace fs = std::filesystem;

namespace {

/// Whether a file can be created in the existing directory `p`: creates a
/// scratch file and removes it again. Empty if it can, else the reason.
std::string creation_error(const fs::path& p) {
  std::string probe = (p / ".contactmg-write-test-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

/// Whether `directory` exists and may be written into, or could be created:
/// its nearest existing ancestor is a writable directory. Leaves nothing
/// behind (an input error must not write anything).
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
  if (const std::string why = creation_error(p); !why.empty())
    throw InputError(fmt::format("{} '{}': the directory '{}' is not writable ({})", what, shown, p.string(), why));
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

void sync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot open '{}' to flush it: {}", path, std::strerror(errno)));
  const int status = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  // Directories on some file systems do not support fsync: nothing to flush.
  if (status != 0 && saved != EINVAL && saved != EROFS)
    throw std::runtime_error(fmt::format("cannot flush '{}': {}", path, std::strerror(saved)));
}

void write_text_file(const std::string& file, const std::string& text) {
  const fs::path target(file);
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  fs::create_directories(parent);
  std::string tmp = (parent / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw std::runtime_error(fmt::format("cannot write '{}': {}", file, std::strerror(errno)));
  ::fchmod(fd, 0644);
  std::size_t done = 0;
  bool ok = true;
  while (ok && done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  const int saved = errno;
  ok = ok && ::fsync(fd) == 0;
  ok = ::close(fd) == 0 && ok;
  if (!ok || ::rename(tmp.c_str(), file.c_str()) != 0) {
    const std::string why = std::strerror(ok ? errno : saved);
    ::unlink(tmp.c_str());
    throw std::runtime_error(fmt::format("cannot write '{}': {}", file, why));
  }
  sync_path(parent.string());
}

}  // namespace cmg::apps
