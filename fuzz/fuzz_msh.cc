// libFuzzer harness: a .msh file read by load_mesh (grid/gmsh_reader.cc).
// gmsh (4.8, Debian's prebuilt, not instrumented) parses the file; what is
// ContactMG's code is everything after: the gmsh model turned into a Mesh
// (cell type, physical groups, node renumbering, facets), the orientation of
// the cells, validate_mesh and the outward orientation of the facets.
//
// Input: bytes that describe a mesh, written as a well-formed .msh 4.1 file
// (structured grids of every cell type with a few damages, or random cells;
// node tags, coordinates, facets, physical groups): gmsh reads such files
// without trouble, so the fuzzing reaches ContactMG's checks (degenerate,
// inverted, duplicated, mixed, dangling and unused entities) instead of
// spending itself on gmsh's parser, which it cannot see.
// With CONTACTMG_FUZZ_MSH_RAW set, inputs starting with '$' are the .msh file
// itself (fuzz/corpus/msh/*.msh): that fuzzes gmsh's own parser, whose bugs
// (heap corruption on a malformed $Nodes section in gmsh 4.8) crash the
// process and are third-party findings (fuzz/README.md).
//
// Accepted failure: std::runtime_error (load_mesh's errors).
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <array>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "fuzz_input.hh"
#include "grid/gmsh_reader.hh"
#include "grid/topology.hh"

namespace {

using cmg::grid::CellType;

// gmsh element types and their node counts: line2, tri3, quad4, tet4, hex8, point.
constexpr int kTypes[] = {1, 2, 3, 4, 5, 15};
int nodes_of(int type) { return type == 1 ? 2 : type == 2 ? 3 : type == 3 ? 4 : type == 4 ? 4 : type == 5 ? 8 : 1; }
CellType cell_type_of(int gmsh_type) {
  return gmsh_type == 2   ? CellType::tri3
         : gmsh_type == 3 ? CellType::quad4
         : gmsh_type == 4 ? CellType::tet4
                          : CellType::hex8;
}

using Point = std::array<double, 3>;

double signed_volume(const std::vector<Point>& x, const std::vector<int>& t) {  // tet, times 6
  double a[3], b[3], c[3];
  for (int j = 0; j < 3; ++j)
    a[j] = x[t[1]][j] - x[t[0]][j], b[j] = x[t[2]][j] - x[t[0]][j], c[j] = x[t[3]][j] - x[t[0]][j];
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
}

// A structured grid of quads, triangles, hexahedra or tetrahedra (valid, counterclockwise / positive).
void structured_cells(FuzzedDataProvider& in, int dim, int type, std::vector<Point>& x,
                      std::vector<std::vector<int>>& cells) {
  const int n[3] = {in.ConsumeIntegralInRange(1, 3), in.ConsumeIntegralInRange(1, 3),
                    dim == 3 ? in.ConsumeIntegralInRange(1, 2) : 0};
  auto id = [&](int i, int j, int k) { return (k * (n[1] + 1) + j) * (n[0] + 1) + i; };
  for (int k = 0; k <= n[2]; ++k)
    for (int j = 0; j <= n[1]; ++j)
      for (int i = 0; i <= n[0]; ++i) x.push_back({double(i), double(j), double(k)});
  for (int k = 0; k < std::max(n[2], 1); ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        std::vector<int> q = {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k)};
        if (dim == 3)
          for (int c = 0; c < 4; ++c) q.push_back(q[c] + (n[0] + 1) * (n[1] + 1));
        if (type == 3 || type == 5) {
          cells.push_back(q);
        } else if (type == 2) {
          cells.push_back({q[0], q[1], q[2]});
          cells.push_back({q[0], q[2], q[3]});
        } else {  // Kuhn: six tetrahedra around the diagonal 0-6
          const int ring[7] = {1, 2, 3, 7, 4, 5, 1};
          for (int r = 0; r < 6; ++r) {
            std::vector<int> t = {q[0], q[ring[r]], q[ring[r + 1]], q[6]};
            if (signed_volume(x, t) < 0) std::swap(t[1], t[2]);
            cells.push_back(t);
          }
        }
      }
}

std::string generated_msh(FuzzedDataProvider& in) {
  const int dim = in.ConsumeBool() ? 3 : 2;
  const bool structured = in.ConsumeIntegralInRange(0, 3) != 0;
  int cell_type = dim == 2 ? (in.ConsumeBool() ? 2 : 3) : (in.ConsumeBool() ? 4 : 5);
  std::vector<Point> x;
  std::vector<std::vector<int>> cells, facets;
  if (structured) {
    structured_cells(in, dim, cell_type, x, cells);
  } else {
    if (in.ConsumeIntegralInRange(0, 9) == 0) cell_type = in.PickValueInArray(kTypes);
    x.resize(in.ConsumeIntegralInRange(1, 40));
    for (auto& p : x)
      for (int j = 0; j < 3; ++j) p[j] = j < dim ? in.ConsumeIntegralInRange(0, 4) * 0.5 : 0.0;
    cells.resize(in.ConsumeIntegralInRange(1, 12));
    for (auto& c : cells)
      for (int k = 0; k < nodes_of(cell_type); ++k) c.push_back(in.ConsumeIntegralInRange<int>(0, x.size() - 1));
  }
  const int n_nodes = int(x.size());
  auto any_node = [&] { return in.ConsumeIntegralInRange(0, n_nodes - 1); };
  auto any_cell = [&] { return in.ConsumeIntegralInRange<int>(0, cells.size() - 1); };
  for (int m = in.ConsumeIntegralInRange(0, 3); m > 0; --m) {  // damage
    std::vector<int>& c = cells[any_cell()];
    switch (in.ConsumeIntegralInRange(0, 4)) {
      case 0:
        if (c.size() > 1) std::swap(c[0], c[in.ConsumeIntegralInRange<int>(1, c.size() - 1)]);
        break;
      case 1:
        c[in.ConsumeIntegralInRange<int>(0, c.size() - 1)] = any_node();
        break;
      case 2:
        cells.push_back(c);
        break;
      case 3:
        x[any_node()][in.ConsumeIntegralInRange(0, dim - 1)] = in.ConsumeFloatingPoint<double>();
        break;
      default:
        x[any_node()][in.ConsumeIntegralInRange(0, dim - 1)] += in.ConsumeFloatingPointInRange(-0.6, 0.6);
    }
  }
  // Facets: faces of cells (interior ones too), sometimes reversed, or any nodes.
  int facet_type = dim == 2 ? 1 : cell_type == 5 ? 3 : 2;
  const bool cell_faces = dim == 2 ? (cell_type == 2 || cell_type == 3) : (cell_type == 4 || cell_type == 5);
  if (in.ConsumeIntegralInRange(0, 15) == 0) facet_type = in.PickValueInArray(kTypes);
  for (int f = in.ConsumeIntegralInRange(0, 12); f > 0; --f) {
    std::vector<int> nodes;
    if (cell_faces && facet_type == (dim == 2 ? 1 : cell_type == 5 ? 3 : 2) && in.ConsumeIntegralInRange(0, 7)) {
      const CellType ct = cell_type_of(cell_type);
      int local[4];
      const int c = any_cell();
      const int n = cmg::grid::cell_facet(ct, in.ConsumeIntegralInRange(0, cmg::grid::n_cell_facets(ct) - 1), local);
      for (int i = 0; i < n; ++i) nodes.push_back(cells[c][local[i]]);
      if (in.ConsumeIntegralInRange(0, 3) == 0) std::reverse(nodes.begin(), nodes.end());
    } else {
      for (int k = 0; k < nodes_of(facet_type); ++k) nodes.push_back(any_node());
    }
    facets.push_back(nodes);
  }

  std::vector<long> tags(n_nodes);
  for (int i = 0; i < n_nodes; ++i) tags[i] = i + 1;
  if (in.ConsumeIntegralInRange(0, 3) == 0)  // sparse, shuffled or repeated tags
    for (auto& t : tags) t = in.ConsumeIntegralInRange<long>(1, 1000000);
  long min_tag = tags[0], max_tag = tags[0];
  for (long t : tags) min_tag = std::min(min_tag, t), max_tag = std::max(max_tag, t);
  const bool dangling = in.ConsumeIntegralInRange(0, 15) == 0;  // one element refers to a node that does not exist

  std::ostringstream out;
  out.precision(17);
  long element = 1;
  auto block = [&](int edim, int type, const std::vector<std::vector<int>>& elements) {
    out << edim << " 1 " << type << ' ' << elements.size() << '\n';
    for (const auto& e : elements) {
      out << element++;
      for (int v : e) out << ' ' << (dangling && element == 2 ? max_tag + 1 : tags[v]);
      out << '\n';
    }
  };
  const bool body_group = in.ConsumeIntegralInRange(0, 7) != 0,
             second_body_group = in.ConsumeIntegralInRange(0, 7) == 0;
  out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n"
      << (2 + second_body_group) << '\n'
      << dim << " 1 \"body\"\n"
      << dim - 1 << " 2 \"side\"\n";
  if (second_body_group) out << dim << " 3 \"other\"\n";
  out << "$EndPhysicalNames\n$Entities\n";
  // Entities: one of the top dimension (the cells), one below (the facets).
  out << "0 " << (dim == 2) << " 1 " << (dim == 3) << '\n';
  for (int d = dim - 1; d <= dim; ++d) {
    out << "1 -1 -1 -1 4 4 4 ";
    if (d == dim)
      out << body_group + second_body_group << (body_group ? " 1" : "") << (second_body_group ? " 3" : "") << " 0\n";
    else
      out << "1 2 0\n";
  }
  out << "$EndEntities\n$Nodes\n1 " << n_nodes << ' ' << min_tag << ' ' << max_tag << '\n'
      << dim << " 1 0 " << n_nodes << '\n';
  for (long t : tags) out << t << '\n';
  for (const Point& p : x) out << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  const long n_elements = long(cells.size() + facets.size());
  out << "$EndNodes\n$Elements\n2 " << n_elements << " 1 " << n_elements << '\n';
  block(dim, cell_type, cells);
  block(dim - 1, facet_type, facets);
  out << "$EndElements\n";
  return out.str();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text;
  static const bool raw = std::getenv("CONTACTMG_FUZZ_MSH_RAW") != nullptr;
  if (raw && size > 0 && data[0] == '$') {
    text.assign(reinterpret_cast<const char*>(data), size);
  } else {
    FuzzedDataProvider in(data, size);
    text = generated_msh(in);
  }
  const std::string file = cmg::fuzz::scratch_file(text, ".msh");
  cmg::fuzz::expect_clean<std::runtime_error>("msh", [&] {
    const cmg::grid::LoadedMesh m = cmg::grid::load_mesh(file);
    if (m.mesh.nodes.empty() || m.mesh.cells.empty()) throw std::logic_error("load_mesh: an empty mesh read");
  });
  return 0;
}
