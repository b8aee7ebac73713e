// The output of `contactmg run` under failure: paths checked before any
// work, non-converged and NaN runs marked as such (exit status 1, report
// status, HDF5/XDMF marks, null summaries, never 0), and the set of files
// published as one (apps/output_set.hh; the kill test is CTest output_kill).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/output_set.hh"
#include "apps/run_output.hh"
#include "test_apps_run.hh"

namespace cmg::apps {
namespace {

namespace fs = std::filesystem;

fs::path scratch_dir(const std::string& name) {
  return fs::temp_directory_path() / ("contactmg_test_output_" + std::to_string(getpid())) / name;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A string attribute of the root group of an HDF5 file ("" if missing).
std::string h5_attribute(const fs::path& file, const char* name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return "";
  std::string value;
  if (H5Aexists(f, name) > 0) {
    const hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    const hid_t t = H5Aget_type(a);
    value.resize(H5Tget_size(t));
    H5Aread(a, t, value.data());
    value = value.c_str();
    H5Tclose(t);
    H5Aclose(a);
  }
  H5Fclose(f);
  return value;
}

/// A 2D double dataset of an HDF5 file (empty if missing).
std::vector<double> h5_doubles(const fs::path& file, const std::string& name) {
  std::vector<double> v;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return v;
  H5E_BEGIN_TRY {
    const hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
    if (d >= 0) {
      const hid_t sp = H5Dget_space(d);
      v.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
      H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
      H5Sclose(sp);
      H5Dclose(d);
    }
  }
  H5E_END_TRY;
  H5Fclose(f);
  return v;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

int status_of(const std::string& args) {
  const std::string cmd = std::string(CONTACTMG_BINARY_DIR) + "/apps/contactmg " + args + " > /dev/null 2>&1";
  const int s = std::system(cmd.c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}

TEST(AppsOutput, MaximaPropagateNaN) {
  EXPECT_TRUE(std::isnan(max_propagating_nan(0.0, NAN)));
  EXPECT_TRUE(std::isnan(max_propagating_nan(NAN, 1.0)));
  EXPECT_EQ(max_propagating_nan(1.0, 2.0), 2.0);
}

// A NaN after the first node (std::max(0, NaN) is 0): null in the report.
TEST(AppsOutput, NaNSummariesAreNullNotZero) {
  RunConfig cfg;
  ProblemData data;
  data.block_size = 2;
  grid::Mesh mesh;
  mesh.dim = 2;
  mesh.nodes.resize(3);
  solver::Vector x(6);
  x << 1e-3, 0.0, NAN, 0.0, 2e-3, 0.0;
  Json r = result_summary(cfg, data, mesh, x, 0.0);
  EXPECT_TRUE(std::isnan(r.at("max_displacement").number()));
  EXPECT_NE(r.dump().find("\"max_displacement\": null"), std::string::npos) << r.dump();
  data.elastic = false;
  data.block_size = 1;
  solver::Vector y(3);
  y << 1.0, NAN, -1.0;
  r = result_summary(cfg, data, mesh, y, 0.0);
  EXPECT_TRUE(std::isnan(r.at("max_solution").number()));
  EXPECT_TRUE(std::isnan(r.at("min_solution").number()));
  // Tiny and huge displacements: the squares must not underflow/overflow.
  data.elastic = true;
  data.block_size = 2;
  x << 3e-200, 4e-200, 0, 0, 0, 0;
  EXPECT_NEAR(result_summary(cfg, data, mesh, x, 0.0).at("max_displacement").number() / 5e-200, 1.0, 1e-12);
}

// One iteration to a tolerance it cannot reach: exit status 1, the report
// says so, and the written fields are marked in the .h5 and the .xdmf.
TEST(AppsOutput, NonConvergedRunIsMarkedEverywhere) {
  const fs::path dir = scratch_dir("nonconverged");
  fs::remove_all(dir);
  RunOptions o;
  o.parameter_file = test::kData + "/square.toml";
  o.overrides = {"mesh.levels=1", "solver.max_iterations=1", "solver.tolerance=1e-14"};
  o.output_directory = dir.string();
  o.json_report = (dir / "report.json").string();
  o.quiet = true;
  Json report;
  EXPECT_EQ(run_command(o, &report), 1);
  EXPECT_FALSE(report.at("converged").boolean());
  EXPECT_EQ(report.at("status").string(), "not converged");
  const Json file_report = Json::parse(read_text(dir / "report.json"));
  EXPECT_EQ(file_report.at("status").string(), "not converged");
  EXPECT_FALSE(file_report.at("levels").at(0).at("history").size() == 0);
  EXPECT_EQ(h5_attribute(dir / "square.h5", "status"), "not converged");
  EXPECT_EQ(h5_attribute(dir / "square.h5", "run_id"), file_report.at("run_id").string());
  const std::string x = read_text(dir / "square.xdmf");
  EXPECT_NE(x.find("Name=\"status\" Value=\"not converged\""), std::string::npos) << x;
  EXPECT_NE(x.find("(NOT CONVERGED)\""), std::string::npos) << x;
  EXPECT_NE(x.find(file_report.at("run_id").string()), std::string::npos) << x;
  // The same run converged: marked so.
  o.overrides = {"mesh.levels=1"};
  EXPECT_EQ(run_command(o, &report), 0);
  EXPECT_EQ(h5_attribute(dir / "square.h5", "status"), "converged");
  EXPECT_EQ(report.at("status").string(), "converged");
  EXPECT_EQ(read_text(dir / "square.xdmf").find("NOT CONVERGED"), std::string::npos);
}

// A diverging solve (a traction of 1e300: the energy overflows, the solver
// stops at a NaN norm): exit status 1, null summaries, never 0.
TEST(AppsOutput, NaNRunExitsOneWithNullSummaries) {
  const fs::path dir = scratch_dir("nan");
  fs::remove_all(dir);
  Json r =
      test::run_parameters("square.toml", {"mesh.levels=1", "boundary.1.traction=[1e300, 1e300]"}, 1, dir.string());
  EXPECT_FALSE(r.at("converged").boolean());
  const std::string text = r.dump();
  EXPECT_NE(text.find("\"energy\": null"), std::string::npos) << text;
  EXPECT_EQ(text.find("\"max_displacement\": 0,"), std::string::npos) << text;
  EXPECT_NE(text.find("\"max_von_mises\": null"), std::string::npos) << text;
  EXPECT_EQ(h5_attribute(dir / "square.h5", "status"), "not converged");
}

// [verification] with fewer exact expressions than solution components
// compared the missing ones with 0 in the L2 error and left them out of the
// nodal error, silently; now an input error before the solve (also for a
// gradient of the wrong size or without exact).
TEST(AppsOutput, AnExactSolutionNeedsOneExpressionPerComponent) {
  const std::string cube = test::kData + "/cube.toml";
  const std::string one = test::input_error_of(cube, {"mesh.levels=0", "verification.exact=[\"x\"]"});
  EXPECT_NE(one.find("[verification]: exact needs 3 entries (one per solution component), got 1"), std::string::npos)
      << one;
  const std::string grad = test::input_error_of(cube, {"mesh.levels=0", "verification.exact=[\"0\", \"0\", \"0\"]",
                                                       "verification.gradient=[\"0\", \"0\", \"0\", \"0\"]"});
  EXPECT_NE(grad.find("gradient needs 9 entries"), std::string::npos) << grad;
  const Json ok = test::run_parameters(cube, {"mesh.levels=0", "verification.exact=[\"0\", \"0\", \"0\"]"});
  EXPECT_GT(ok.at("result").at("verification").at("l2_error").number(), 0.0);
}

// As root, access() passes every path: the report path must be tried.
TEST(AppsOutput, UnwritableReportIsFoundBeforeAnyWork) {
  const fs::path dir = scratch_dir("unwritable");
  fs::remove_all(dir);
  const std::string run = "run " + test::kData + "/square.toml --quiet --set mesh.levels=1 --output " + dir.string();
  EXPECT_EQ(status_of(run + " --json /proc/contactmg_report.json"), 2);
  EXPECT_FALSE(fs::exists(dir)) << "output written before the report path was found unwritable";
  EXPECT_EQ(status_of(run + " --json " + (dir / "square.h5").string()), 2);  // a file of the set
}

// The visible names are links into the published run folder; a second run
// replaces the whole set and removes the first run's folder.
TEST(AppsOutput, SetIsPublishedAsOne) {
  const fs::path dir = scratch_dir("set");
  fs::remove_all(dir);
  RunOptions o;
  o.parameter_file = test::kData + "/square.toml";
  o.overrides = {"mesh.levels=1", "output.per_level=true", "solver.levels=all", "solver.first_level=0"};
  o.output_directory = dir.string();
  o.json_report = (dir / "square.json").string();
  o.quiet = true;
  Json first, second;
  ASSERT_EQ(run_command(o, &first), 0);
  for (const char* f : {"square.json", "square_level0.xdmf", "square_level0.h5", "square_level1.xdmf"}) {
    EXPECT_TRUE(fs::is_symlink(dir / f)) << f;
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  o.overrides = {"mesh.levels=1"};
  ASSERT_EQ(run_command(o, &second), 0);
  EXPECT_NE(first.at("run_id").string(), second.at("run_id").string());
  EXPECT_EQ(Json::parse(read_text(dir / "square.json")).at("run_id").string(), second.at("run_id").string());
  EXPECT_EQ(h5_attribute(dir / "square.h5", "run_id"), second.at("run_id").string());
  EXPECT_FALSE(fs::exists(fs::symlink_status(dir / "square_level0.xdmf"))) << "a link of the old set was kept";
  int folders = 0;
  for (const auto& e : fs::directory_iterator(dir)) folders += e.is_directory() && !e.is_symlink();
  EXPECT_EQ(folders, 1);
  // A report outside the output folder is written alone (atomically).
  o.json_report = (dir.parent_path() / "set_report.json").string();
  ASSERT_EQ(run_command(o, &second), 0);
  EXPECT_FALSE(fs::is_symlink(o.json_report));
  EXPECT_EQ(Json::parse(read_text(o.json_report)).at("run_id").string(), second.at("run_id").string());
}

// A large-deformation run writes its load steps as they complete: one
// temporal collection (the start and every load step, with the moved .stl
// platen beside the body), the force per step as CSV and as a PNG plot.
// The homogeneous compression has a uniform contact pressure |P11|.
TEST(AppsOutput, LoadStepsOfALargeDeformationRun) {
  const fs::path dir = scratch_dir("load_steps");
  fs::remove_all(dir);
  const Json r = test::run_parameters("compression_neo_hooke_stl.toml", {"mesh.levels=0"}, 0, dir.string());
  const std::string x = read_text(dir / "compression_neo_hooke_stl.xdmf");
  EXPECT_NE(x.find("CollectionType=\"Temporal\""), std::string::npos) << x;
  EXPECT_EQ(count(x, "<Time Value="), 11u);  // t = 0 and 10 load steps
  EXPECT_EQ(count(x, "Name=\"obstacle "), 11u);
  EXPECT_NE(x.find("Name=\"status\" Value=\"converged\""), std::string::npos);
  EXPECT_NE(x.find("<Time Value=\"0.5\"/>"), std::string::npos) << x;
  const fs::path h5 = dir / "compression_neo_hooke_stl.h5";
  EXPECT_EQ(h5_attribute(h5, "status"), "converged");
  const std::vector<double> pressure = h5_doubles(h5, "/steps/10/fields/contact_pressure");
  const std::vector<double> active = h5_doubles(h5, "/steps/10/fields/contact_active");
  ASSERT_EQ(pressure.size(), 27u);  // N = 2: 3 x 3 x 3 nodes
  int touching = 0;
  for (std::size_t i = 0; i < pressure.size(); ++i)
    if (active[i] > 0.5) {
      ++touching;
      EXPECT_NEAR(pressure[i], 0.935352, 1e-5) << "node " << i;
    }
  EXPECT_EQ(touching, 9);
  EXPECT_EQ(h5_doubles(h5, "/steps/10/fields/cauchy_stress").size(), 8u * 6u);
  // The platen's bottom face, z = 1 in the file, is at 1 − 0.5 at full load, at 1 − 0.25 halfway.
  for (const auto& [step, z] : {std::pair{10, 0.5}, std::pair{5, 0.75}, std::pair{0, 1.0}}) {
    const std::vector<double> pts = h5_doubles(h5, "/steps/" + std::to_string(step) + "/surface/geometry");
    ASSERT_FALSE(pts.empty());
    double zmin = 1e300;
    for (std::size_t i = 2; i < pts.size(); i += 3) zmin = std::min(zmin, pts[i]);
    EXPECT_NEAR(zmin, z, 1e-12) << "step " << step;
  }
  // One CSV row per load step; the last has the closed-form force.
  const std::string csv = read_text(dir / "compression_neo_hooke_stl_load_steps.csv");
  EXPECT_EQ(count(csv, "\n"), 11u);
  const std::string last = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  double load, dx, dy, dz, fx, fy, fz;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &load, &dx, &dy, &dz, &fx, &fy, &fz), 7) << last;
  EXPECT_DOUBLE_EQ(load, 1.0);
  EXPECT_DOUBLE_EQ(dz, -0.5);
  EXPECT_NEAR(fz, -0.935352, 1e-6);
  EXPECT_GT(fs::file_size(dir / "compression_neo_hooke_stl_force.png"), 1000u);
  // The report has the final contact figures too.
  EXPECT_NEAR(r.at("result").at("contact").at("total_force").at(2).number(), -0.935352, 1e-6);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cmg::apps
