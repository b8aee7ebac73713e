#include "apps/solution_file.hh"

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>

#include "apps/output_paths.hh"
#include "apps/parameters.hh"

namespace cmg::apps {

static const char kMagic[8] = {'C', 'M', 'G', 'S', 'O', 'L', '2', '\0'};
static const char kMagicBefore[8] = {'C', 'M', 'G', 'S', 'O', 'L', '1', '\0'};

std::uint64_t mesh_fingerprint(const grid::Mesh& mesh) {
  std::uint64_t h = 14695981039346656037ull;
  const auto* p = reinterpret_cast<const unsigned char*>(mesh.nodes.data());
  for (std::size_t k = 0; k < mesh.nodes.size() * sizeof(grid::Point); ++k) h = (h ^ p[k]) * 1099511628211ull;
  return h == 0 ? 1 : h;
}

void write_solutions(const std::string& file, const std::map<int, solver::Vector>& solutions,
                     const std::map<int, std::uint64_t>& meshes) {
  std::string bytes(kMagic, 8);
  auto put = [&](const void* p, std::size_t n) { bytes.append(static_cast<const char*>(p), n); };
  const std::int64_t count = static_cast<std::int64_t>(solutions.size());
  put(&count, sizeof count);
  for (const auto& [level, x] : solutions) {
    const std::int64_t l = level, n = x.size();
    const std::uint64_t mesh = meshes.count(level) ? meshes.at(level) : 0;
    put(&l, sizeof l);
    put(&n, sizeof n);
    put(&mesh, sizeof mesh);
    put(x.data(), static_cast<std::size_t>(n) * sizeof(double));
  }
  write_text_file(file, bytes);  // atomic: a reader never finds a partial file
}

std::map<int, solver::Vector> read_solutions(const std::string& file, std::map<int, std::uint64_t>* meshes) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(file + ": cannot open the solution file");
  // Every count and size is checked against the bytes the file has before
  // anything is allocated: a corrupt header must not ask for 2^33 doubles.
  const std::streamoff file_size = in.tellg();
  in.seekg(0);
  char magic[8];
  in.read(magic, 8);
  if (in && std::memcmp(magic, kMagicBefore, 8) == 0)
    throw InputError(file +
                     ": a solution file of an older ContactMG, without the mesh fingerprints (the nodes of refined "
                     "levels are numbered differently now): write it again with --solutions-out");
  if (!in || std::memcmp(magic, kMagic, 8) != 0) throw InputError(file + ": not a ContactMG solution file");
  std::int64_t count = 0;
  in.read(reinterpret_cast<char*>(&count), sizeof count);
  if (!in) throw InputError(file + ": truncated solution file (no level count)");
  constexpr std::int64_t header = 8 + sizeof count, level_header = 3 * sizeof(std::int64_t);
  std::int64_t left = file_size - header;
  if (count < 0 || count > left / level_header)
    throw InputError(
        fmt::format("{}: malformed solution file: {} levels in a file of {} bytes", file, count, file_size));
  std::map<int, solver::Vector> out;
  for (std::int64_t k = 0; k < count; ++k) {
    std::int64_t l = 0, n = 0;
    std::uint64_t mesh = 0;
    in.read(reinterpret_cast<char*>(&l), sizeof l);
    in.read(reinterpret_cast<char*>(&n), sizeof n);
    in.read(reinterpret_cast<char*>(&mesh), sizeof mesh);
    if (!in) throw InputError(fmt::format("{}: truncated solution file (entry {} of {})", file, k, count));
    left -= level_header;
    if (l < 0 || l > std::numeric_limits<int>::max())
      throw InputError(fmt::format("{}: malformed solution file: level {} (entry {})", file, l, k));
    if (n < 0 || n > left / std::int64_t(sizeof(double)))
      throw InputError(fmt::format("{}: malformed solution file: level {} claims {} values, the file has {} bytes left",
                                   file, l, n, left));
    if (out.count(static_cast<int>(l)))
      throw InputError(fmt::format("{}: malformed solution file: level {} twice", file, l));
    solver::Vector x(n);
    in.read(reinterpret_cast<char*>(x.data()), static_cast<std::streamsize>(n * sizeof(double)));
    if (!in) throw InputError(fmt::format("{}: truncated solution file (level {})", file, l));
    left -= n * std::int64_t(sizeof(double));
    out[static_cast<int>(l)] = std::move(x);
    if (meshes) (*meshes)[static_cast<int>(l)] = mesh;
  }
  if (left != 0)
    throw InputError(fmt::format("{}: malformed solution file: {} bytes after the last level", file, left));
  return out;
}

}  // namespace cmg::apps
