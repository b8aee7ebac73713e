#include "apps/solution_file.hh"

#include <cstdint>
#include <cstring>
#include <fstream>

#include "apps/output_paths.hh"
#include "apps/parameters.hh"

namespace cmg::apps {

static const char kMagic[8] = {'C', 'M', 'G', 'S', 'O', 'L', '1', '\0'};

void write_solutions(const std::string& file, const std::map<int, solver::Vector>& solutions) {
  std::string bytes(kMagic, 8);
  auto put = [&](const void* p, std::size_t n) { bytes.append(static_cast<const char*>(p), n); };
  const std::int64_t count = static_cast<std::int64_t>(solutions.size());
  put(&count, sizeof count);
  for (const auto& [level, x] : solutions) {
    const std::int64_t l = level, n = x.size();
    put(&l, sizeof l);
    put(&n, sizeof n);
    put(x.data(), static_cast<std::size_t>(n) * sizeof(double));
  }
  write_text_file(file, bytes);  // atomic: a reader never finds a partial file
}

std::map<int, solver::Vector> read_solutions(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file + ": cannot open the solution file");
  char magic[8];
  in.read(magic, 8);
  if (!in || std::memcmp(magic, kMagic, 8) != 0) throw InputError(file + ": not a ContactMG solution file");
  std::int64_t count = 0;
  in.read(reinterpret_cast<char*>(&count), sizeof count);
  std::map<int, solver::Vector> out;
  for (std::int64_t k = 0; k < count && in; ++k) {
    std::int64_t l = 0, n = 0;
    in.read(reinterpret_cast<char*>(&l), sizeof l);
    in.read(reinterpret_cast<char*>(&n), sizeof n);
    if (!in || n < 0 || n > (std::int64_t(1) << 34)) throw InputError(file + ": malformed solution file");
    solver::Vector x(n);
    in.read(reinterpret_cast<char*>(x.data()), static_cast<std::streamsize>(n * sizeof(double)));
    out[static_cast<int>(l)] = std::move(x);
  }
  if (!in) throw InputError(file + ": truncated solution file");
  return out;
}

}  // namespace cmg::apps
