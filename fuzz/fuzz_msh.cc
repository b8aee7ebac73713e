// libFuzzer harness: a .msh file read by load_mesh (grid/gmsh_reader.cc).
// gmsh (4.8, Debian's prebuilt, not instrumented) parses the file; what is
// ContactMG's code is everything after: the gmsh model turned into a Mesh
// (cell type, physical groups, node renumbering, facets), the orientation of
// the cells, validate_mesh and the outward orientation of the facets.
//
// Input: bytes starting with '$' are the .msh file itself (the seeds). Other
// bytes describe a mesh that is written as a well-formed .msh 4.1 file: gmsh
// reads it without trouble, so the fuzzing reaches ContactMG's checks
// (degenerate, inverted, duplicated, mixed, dangling and unused entities)
// instead of spending itself on gmsh's parser, which it cannot see.
//
// A crash whose stack lies inside libgmsh is gmsh's, not ContactMG's: see
// fuzz/README.md. Accepted failure: std::runtime_error (load_mesh's errors).
#include <fuzzer/FuzzedDataProvider.h>

#include <sstream>
#include <stdexcept>
#include <vector>

#include "fuzz_input.hh"
#include "grid/gmsh_reader.hh"

namespace {

// gmsh element types and their node counts: line2, tri3, quad4, tet4, hex8, point.
constexpr int kTypes[] = {1, 2, 3, 4, 5, 15};
int nodes_of(int type) { return type == 1 ? 2 : type == 2 ? 3 : type == 3 ? 4 : type == 4 ? 4 : type == 5 ? 8 : 1; }

std::string generated_msh(FuzzedDataProvider& in) {
  const int dim = in.ConsumeBool() ? 3 : 2;
  const int cell_type = in.ConsumeIntegralInRange(0, 9) == 0
                            ? in.PickValueInArray(kTypes)
                            : (dim == 2 ? (in.ConsumeBool() ? 2 : 3) : (in.ConsumeBool() ? 4 : 5));
  const int facet_type = in.ConsumeIntegralInRange(0, 9) == 0 ? in.PickValueInArray(kTypes)
                                                              : (dim == 2         ? 1
                                                                 : cell_type == 5 ? 3
                                                                                  : 2);
  const bool body_group = in.ConsumeBool(), second_body_group = in.ConsumeIntegralInRange(0, 7) == 0;
  const int n_nodes = in.ConsumeIntegralInRange(1, 40);
  std::vector<long> tags(n_nodes);
  for (int i = 0; i < n_nodes; ++i) tags[i] = i + 1;
  if (in.ConsumeIntegralInRange(0, 3) == 0)  // sparse or shuffled tags
    for (auto& t : tags) t = in.ConsumeIntegralInRange<long>(1, 1000000);
  std::ostringstream nodes;
  long min_tag = tags[0], max_tag = tags[0];
  for (long t : tags) min_tag = std::min(min_tag, t), max_tag = std::max(max_tag, t), nodes << t << '\n';
  for (int i = 0; i < n_nodes; ++i) {
    for (int j = 0; j < 3; ++j) {
      double x = j < dim ? in.ConsumeIntegralInRange(0, 4) * 0.5 : 0.0;
      if (in.ConsumeIntegralInRange(0, 31) == 0) x = in.ConsumeFloatingPoint<double>();
      nodes << x << (j < 2 ? ' ' : '\n');
    }
  }
  auto node_tag = [&] {
    return in.ConsumeIntegralInRange(0, 63) == 0 ? in.ConsumeIntegralInRange<long>(0, 2000000)
                                                 : tags[in.ConsumeIntegralInRange(0, n_nodes - 1)];
  };
  long element = 1;
  auto block = [&](int edim, int entity, int type, int count) {
    std::ostringstream b;
    b << edim << ' ' << entity << ' ' << type << ' ' << count << '\n';
    for (int e = 0; e < count; ++e) {
      b << element++;
      for (int k = 0; k < nodes_of(type); ++k) b << ' ' << node_tag();
      b << '\n';
    }
    return b.str();
  };
  const std::string cells = block(dim, 1, cell_type, in.ConsumeIntegralInRange(1, 12));
  const std::string facets = block(dim - 1, 1, facet_type, in.ConsumeIntegralInRange(0, 12));
  const long n_elements = element - 1;

  std::ostringstream msh;
  msh << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n"
      << (2 + second_body_group) << '\n'
      << dim << " 1 \"body\"\n"
      << dim - 1 << " 2 \"side\"\n";
  if (second_body_group) msh << dim << " 3 \"other\"\n";
  msh << "$EndPhysicalNames\n$Entities\n";
  // Entities: one of the top dimension (the cells), one below (the facets).
  const int count[4] = {0, dim == 2 ? 1 : 0, dim == 2 ? 1 : 1, dim == 3 ? 1 : 0};
  msh << count[0] << ' ' << count[1] << ' ' << count[2] << ' ' << count[3] << '\n';
  for (int d = 1; d <= 3; ++d) {
    if (!count[d]) continue;
    msh << "1 -1 -1 -1 4 4 4 ";
    if (d == dim) {
      const int n = body_group + second_body_group;
      msh << n << (body_group ? " 1" : "") << (second_body_group ? " 3" : "") << " 0\n";
    } else {
      msh << "1 2 0\n";
    }
  }
  msh << "$EndEntities\n$Nodes\n1 " << n_nodes << ' ' << min_tag << ' ' << max_tag << '\n'
      << dim << " 1 0 " << n_nodes << '\n'
      << nodes.str() << "$EndNodes\n$Elements\n2 " << n_elements << " 1 " << n_elements << '\n'
      << cells << facets << "$EndElements\n";
  return msh.str();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text;
  if (size > 0 && data[0] == '$') {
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
