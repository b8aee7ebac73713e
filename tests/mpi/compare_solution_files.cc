// compare_solution_files SERIAL.h5 PARALLEL.h5 TOLERANCE: the solution file
// of `contactmg run` against that of `contactmg-mpi run` on the same problem
// (tests/mpi/run_against_serial.py). The two number nodes and cells
// differently, so nodes are matched by their coordinates (refinement puts
// them at the same points) and cells by their matched nodes; then every
// field of the serial file must be in the parallel one, with the same
// number of entities, and agree to TOLERANCE relative to the field's largest
// value. Files of meshes with several bodies hold one grid per body
// (/bodies/b/...), compared body by body. Prints one line per field; exit 0
// if all agree, 1 otherwise.
#include <hdf5.h>
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct Table {
  std::size_t rows = 0, cols = 0;
  std::vector<double> values;
};

class File {
 public:
  explicit File(const std::string& path) : path_(path) {
    id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (id_ < 0) throw std::runtime_error("cannot open " + path);
  }
  ~File() { H5Fclose(id_); }
  Table read(const std::string& name) const {
    hid_t set = H5Dopen2(id_, name.c_str(), H5P_DEFAULT);
    if (set < 0) throw std::runtime_error(path_ + " has no dataset " + name);
    hid_t space = H5Dget_space(set);
    hsize_t dims[2] = {0, 1};
    const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
    Table t;
    t.rows = dims[0];
    t.cols = rank == 2 ? dims[1] : 1;
    t.values.resize(t.rows * t.cols);
    const herr_t status = H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.values.data());
    H5Sclose(space);
    H5Dclose(set);
    if (status < 0) throw std::runtime_error("cannot read " + name + " from " + path_);
    return t;
  }
  bool has(const std::string& name) const { return H5Lexists(id_, name.c_str(), H5P_DEFAULT) > 0; }
  std::vector<std::string> fields(const std::string& prefix) const {
    std::vector<std::string> names;
    hid_t group = H5Gopen2(id_, (prefix + "/fields").c_str(), H5P_DEFAULT);
    if (group < 0) return names;
    H5Literate(
        group, H5_INDEX_NAME, H5_ITER_INC, nullptr,
        [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
          static_cast<std::vector<std::string>*>(out)->push_back(name);
          return 0;
        },
        &names);
    H5Gclose(group);
    return names;
  }

 private:
  std::string path_;
  hid_t id_ = -1;
};

std::array<long, 3> key(const double* p) {
  return {std::lround(p[0] * 1e9), std::lround(p[1] * 1e9), std::lround(p[2] * 1e9)};
}

/// One grid: the file's root, or a body's group (prefix "/bodies/b").
int compare_grid(const File& serial, const File& parallel, const std::string& prefix, double tolerance) {
  const Table xs = serial.read(prefix + "/mesh/geometry"), xp = parallel.read(prefix + "/mesh/geometry");
  const Table ts = serial.read(prefix + "/mesh/topology"), tp = parallel.read(prefix + "/mesh/topology");
  if (xs.rows != xp.rows || ts.rows != tp.rows || ts.cols != tp.cols) {
    std::printf("meshes differ: %zu nodes, %zu cells against %zu nodes, %zu cells\n", xs.rows, ts.rows, xp.rows,
                tp.rows);
    return 1;
  }
  // Parallel node i is serial node node_of[i]; parallel cell c is serial cell cell_of[c].
  std::map<std::array<long, 3>, long> where;
  for (std::size_t i = 0; i < xs.rows; ++i) where.emplace(key(&xs.values[3 * i]), static_cast<long>(i));
  std::vector<long> node_of(xp.rows);
  for (std::size_t i = 0; i < xp.rows; ++i) {
    auto it = where.find(key(&xp.values[3 * i]));
    if (it == where.end()) {
      std::printf("parallel node %zu (%g, %g, %g) is no serial node\n", i, xp.values[3 * i], xp.values[3 * i + 1],
                  xp.values[3 * i + 2]);
      return 1;
    }
    node_of[i] = it->second;
  }
  const std::size_t npc = ts.cols;
  std::map<std::vector<long>, long> cell_where;
  for (std::size_t c = 0; c < ts.rows; ++c) {
    std::vector<long> k(ts.values.begin() + c * npc, ts.values.begin() + (c + 1) * npc);
    std::sort(k.begin(), k.end());
    cell_where.emplace(k, static_cast<long>(c));
  }
  std::vector<long> cell_of(tp.rows);
  for (std::size_t c = 0; c < tp.rows; ++c) {
    std::vector<long> k(npc);
    for (std::size_t j = 0; j < npc; ++j) k[j] = node_of.at(static_cast<std::size_t>(tp.values[c * npc + j]));
    std::sort(k.begin(), k.end());
    auto it = cell_where.find(k);
    if (it == cell_where.end()) {
      std::printf("parallel cell %zu is no serial cell\n", c);
      return 1;
    }
    cell_of[c] = it->second;
  }
  int status = 0;
  const std::vector<std::string> parallel_fields = parallel.fields(prefix);
  for (const std::string& name : serial.fields(prefix)) {
    if (std::find(parallel_fields.begin(), parallel_fields.end(), name) == parallel_fields.end()) {
      std::printf("field %s: missing in the parallel file\n", name.c_str());
      status = 1;
      continue;
    }
    const Table fs = serial.read(prefix + "/fields/" + name), fp = parallel.read(prefix + "/fields/" + name);
    if (fs.rows != fp.rows || fs.cols != fp.cols) {
      std::printf("field %s: %zu x %zu against %zu x %zu\n", name.c_str(), fs.rows, fs.cols, fp.rows, fp.cols);
      status = 1;
      continue;
    }
    const std::vector<long>& map = fs.rows == xs.rows ? node_of : cell_of;
    double scale = 0, diff = 0;
    for (double v : fs.values) scale = std::max(scale, std::abs(v));
    for (std::size_t r = 0; r < fp.rows; ++r)
      for (std::size_t k = 0; k < fs.cols; ++k)
        diff = std::max(diff, std::abs(fp.values[r * fs.cols + k] - fs.values[map[r] * fs.cols + k]));
    const double relative = diff / (scale > 0 ? scale : 1.0);
    const bool ok = relative <= tolerance;
    std::printf("%sfield %s: %zu x %zu, largest difference %.3e relative to %.3e%s\n",
                prefix.empty() ? "" : (prefix.substr(1) + ": ").c_str(), name.c_str(), fs.rows, fs.cols, relative,
                scale, ok ? "" : "  FAILED");
    status = ok ? status : 1;
  }
  return status;
}

/// Every grid of the serial file (one per body, if it has bodies) against
/// the parallel file's grid of the same name.
int compare(const std::string& serial_path, const std::string& parallel_path, double tolerance) {
  const File serial(serial_path), parallel(parallel_path);
  if (!serial.has("/bodies")) return compare_grid(serial, parallel, "", tolerance);
  int status = 0, b = 0;
  for (; serial.has("/bodies/" + std::to_string(b)); ++b)
    status = std::max(status, compare_grid(serial, parallel, "/bodies/" + std::to_string(b), tolerance));
  if (parallel.has("/bodies/" + std::to_string(b))) {
    std::printf("the parallel file has more bodies than the serial one's %d\n", b);
    status = 1;
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);  // the parallel libhdf5 (here used serially) wants MPI up
  int status = 2;
  if (argc != 4) {
    std::fprintf(stderr, "usage: compare_solution_files SERIAL.h5 PARALLEL.h5 TOLERANCE\n");
  } else {
    try {
      status = compare(argv[1], argv[2], std::stod(argv[3]));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "compare_solution_files: %s\n", e.what());
    }
  }
  MPI_Finalize();
  return status;
}
