// Resource guards of `contactmg run` (apps/resource_limits.hh; reliability issue, class 11). Asserted: memory sizes
// parse in binary units and bad ones are refused naming the option; the size estimate is a lower bound of what a
// run really uses (peak resident memory of a real run of each element type, measured here) and not far below it;
// runaway inputs are refused before the work, with the estimate and the limit: too many levels (estimated from the
// coarse mesh), a mesh size that would mesh a .geo into 1e8 cells (estimated before meshing), a small --max-memory.
#include <gtest/gtest.h>

#include <string>

#include "apps/memory.hh"
#include "apps/parameters.hh"
#include "apps/resource_limits.hh"
#include "apps/run_config.hh"
#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"
#include "test_apps_run.hh"

using namespace cmg::apps;

TEST(MemorySize, BinaryUnitsAndErrors) {
  EXPECT_EQ(parse_memory_size("16G", "--max-memory"), std::size_t{16} << 30);
  EXPECT_EQ(parse_memory_size("800m", "--max-memory"), std::size_t{800} << 20);
  EXPECT_EQ(parse_memory_size("1.5GiB", "--max-memory"), std::size_t{3} << 29);
  EXPECT_EQ(parse_memory_size("4096", "--max-memory"), 4096u);
  for (const char* bad : {"lots", "", "-1G", "0", "12Q", "nanG", "1e30"}) {
    try {
      parse_memory_size(bad, "--max-memory");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--max-memory"), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(default_memory_limit(), std::size_t{1} << 28);
  EXPECT_LE(default_memory_limit(), machine_memory_bytes());
}

// The estimate from the coarse mesh counts the finest level's cells exactly and its nodes from below.
TEST(SizeEstimate, CountsCellsExactlyAndNodesFromBelow) {
  for (const char* file : {"square.geo", "square_quad.geo", "cube.geo", "cube_hex.geo"}) {
    SCOPED_TRACE(file);
    cmg::grid::LoadedMesh loaded = cmg::grid::load_mesh(test::kData + "/" + file, {});
    const cmg::grid::Mesh coarse = loaded.mesh;
    const int levels = coarse.dim == 2 ? 4 : 2;
    const cmg::grid::GridHierarchy h(std::move(loaded.mesh), levels, loaded.projector.get());
    const SizeEstimate e = estimate_run_size(coarse, levels, coarse.dim);
    EXPECT_EQ(e.cells, h.finest().n_cells());
    EXPECT_LE(e.nodes, h.finest().n_nodes());
    EXPECT_GE(e.nodes, 0.5 * h.finest().n_nodes());
    EXPECT_EQ(e.dofs, e.nodes * coarse.dim);
  }
}

// A lower bound of a real run: the peak resident memory of this process after running a problem of about 2e5 dofs
// (2D elasticity on triangles, 3D on tetrahedra) is above the estimate, and the estimate is not far below (the
// guard must refuse what cannot fit, not only what is absurd).
TEST(SizeEstimate, IsALowerBoundOfARealRun) {
  struct Case {
    const char* file;
    std::vector<std::string> sets;
  };
  // Smaller peak first: the peak of the process is the high-water mark of all runs so far.
  for (const Case& c : {Case{"cube.toml", {"mesh.levels=3"}}, Case{"square.toml", {"mesh.levels=7"}}}) {
    SCOPED_TRACE(c.file);
    const Json r = test::run_parameters(test::kData + "/" + c.file, c.sets);
    cmg::grid::MeshReadOptions o;
    const RunConfig cfg = read_run_config(test::kData + "/" + c.file, c.sets);
    o.mesh_size = cfg.mesh_size;
    o.parameters = cfg.geo_parameters;
    const cmg::grid::Mesh coarse = cmg::grid::load_mesh(cfg.mesh_file, o).mesh;
    const SizeEstimate e = estimate_run_size(coarse, cfg.levels, coarse.dim);
    const double peak = r.at("peak_memory_bytes").number();
    std::printf("%s: estimate %s for %.0f dofs, peak %s\n", c.file, format_bytes(e.bytes).c_str(), e.dofs,
                format_bytes(peak).c_str());
    EXPECT_LT(e.bytes, peak);
    EXPECT_GT(e.bytes, 0.1 * peak);
  }
}

TEST(ResourceGuards, RunawaySizesAreRefusedBeforeTheWork) {
  const std::string square = test::kData + "/square.toml";
  // 12 levels of the square: ~5e8 cells (from the coarse mesh: bad_alloc after 19 s before the guard).
  const std::string levels = test::input_error_of(square, {"mesh.levels=12"});
  EXPECT_NE(levels.find("mesh.levels = 12"), std::string::npos) << levels;
  EXPECT_NE(levels.find("memory limit"), std::string::npos) << levels;
  // mesh.size = 1e-4: at least 1e8 triangles, refused before gmsh meshes them (ran until killed before).
  const std::string size = test::input_error_of(square, {"mesh.size=1e-4"});
  EXPECT_NE(size.find("at least 100000000 cells"), std::string::npos) << size;
  // The tetrahedral cube (meshed by its .geo's own sizes, no mesh.size) refined 9 times: refused from the coarse
  // mesh, with the estimate and the limit.
  const std::string tet = test::input_error_of(test::kData + "/cube.toml", {"mesh.levels=9"});
  EXPECT_NE(tet.find("memory limit"), std::string::npos) << tet;
  EXPECT_NE(tet.find("dofs on level 9"), std::string::npos) << tet;
  // --max-memory below what a small run needs.
  RunOptions o;
  o.parameter_file = square;
  o.overrides = {"mesh.levels=4", "output.write=false"};
  o.quiet = true;
  o.max_memory = "1M";
  try {
    run_command(o);
    ADD_FAILURE() << "--max-memory 1M accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--max-memory"), std::string::npos) << e.what();
  }
  // Within the limit: runs.
  EXPECT_EQ(test::run_parameters(square, {"mesh.levels=2"}).at("converged").boolean(), true);
}
