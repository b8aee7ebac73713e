// The `contactmg` command line's exit-status contract (README): 0 success,
// 1 not converged, 2 bad input — usage errors included (a missing argument,
// an unknown option or subcommand), 3 other errors; --help is success.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

int status_of(const std::string& args) {
  const std::string cmd = std::string(CONTACTMG_BINARY_DIR) + "/apps/contactmg " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(CommandLine, UsageErrorsExitWithStatus2) {
  EXPECT_EQ(status_of(""), 2);  // no subcommand
  EXPECT_EQ(status_of("frobnicate"), 2);
  EXPECT_EQ(status_of("run"), 2);  // no parameter file
  EXPECT_EQ(status_of(std::string("run ") + CONTACTMG_DATA_DIR + "/hertz_cylinder.toml --bogus"), 2);
  EXPECT_EQ(status_of("compare"), 2);
  EXPECT_EQ(status_of(std::string("run ") + CONTACTMG_DATA_DIR + "/no_such_file.toml"), 2);
  EXPECT_EQ(status_of(std::string("run ") + CONTACTMG_DATA_DIR), 2);  // a directory
}

TEST(CommandLine, CompareLevelsAndSolversAreCheckedFirst) {
  const std::string params =
      std::string(CONTACTMG_DATA_DIR) + "/hertz_cylinder.toml --output /tmp/contactmg_cli_" + std::to_string(getpid());
  EXPECT_EQ(status_of("compare " + params + " --levels 1:2:9"), 2);
  EXPECT_EQ(status_of("compare " + params + " --levels 1:x"), 2);
  EXPECT_EQ(status_of("compare " + params + " --solvers tnnmg,mg-cg"), 2);  // linear solver, constrained problem
  EXPECT_EQ(status_of("compare " + params + " --solvers ../../evil"), 2);
}

// contactmg itself never runs the PETSc solvers: with PETSc they are
// contactmg-petsc's, without it the build has none; either way bad input.
TEST(CommandLine, PetscSolversAreNotRunByContactmg) {
  const std::string params = std::string(CONTACTMG_DATA_DIR) + "/membrane_obstacle.toml --set output.write=false";
  EXPECT_EQ(status_of("run " + params + " --set solver.type=petsc-rsls"), 2);
  EXPECT_EQ(status_of("run " + params + " --set solver.type=petsc-ssls"), 2);
  EXPECT_EQ(status_of("run " + params + " --set solver.type=petsc-bogus"), 2);
}

TEST(CommandLine, AReferenceOfTheWrongSizeIsAnInputError) {
  const std::string dir = "/tmp/contactmg_cli_ref_" + std::to_string(getpid());
  const std::string square = std::string(CONTACTMG_DATA_DIR) + "/square.toml --quiet --set output.write=false";
  ASSERT_EQ(status_of("run " + square + " --set mesh.levels=1 --set solver.levels=all --solutions-out " + dir + ".bin"),
            0);
  EXPECT_EQ(status_of("run " + square + " --set mesh.levels=1 --set solver.levels=all --reference " + dir + ".bin"), 0);
  // The same mesh in the other node numbering: the same sizes, other nodes.
  EXPECT_EQ(status_of("run " + square + " --set mesh.levels=1 --set solver.levels=all " +
                      "--set mesh.node_ordering=refinement --reference " + dir + ".bin"),
            2);
  // The same level of a finer mesh: other sizes, which must not be ignored.
  EXPECT_EQ(status_of("run " + square + " --set mesh.levels=1 --set mesh.size=0.05 --set solver.levels=all " +
                      "--reference " + dir + ".bin"),
            2);
}

TEST(CommandLine, OutputPathsAreCheckedBeforeAnyWork) {
  const std::string file = "/tmp/contactmg_cli_file_" + std::to_string(getpid());
  const std::string dir = file + "_dir";
  ASSERT_EQ(std::system(("touch " + file + " && mkdir -p " + dir).c_str()), 0);
  const std::string square = std::string("run ") + CONTACTMG_DATA_DIR + "/square.toml --quiet";
  EXPECT_EQ(status_of(square + " --output " + file), 2);                    // a file as output directory
  EXPECT_EQ(status_of(square + " --output " + dir + " --json " + dir), 2);  // a directory as report
  EXPECT_EQ(status_of(square + " --output " + dir + " --json " + file + "/report.json"), 2);  // under a file
  EXPECT_EQ(status_of("bench --quick --output " + dir), 2);
  EXPECT_EQ(status_of(std::string("compare ") + CONTACTMG_DATA_DIR + "/square.toml --output " + file), 2);
  EXPECT_EQ(status_of(square + " --output " + dir + " --json " + dir + "/report.json"), 0);
}

TEST(CommandLine, HelpIsSuccess) {
  EXPECT_EQ(status_of("--help"), 0);
  EXPECT_EQ(status_of("run --help"), 0);
}

}  // namespace

// bench --set reaches every case: a value no case accepts makes each of
// them a bad-input run (status 2), named in the JSON file's overrides.
TEST(CommandLine, BenchOverridesReachEveryCase) {
  const std::string dir = "/tmp/contactmg_cli_bench_" + std::to_string(getpid());
  EXPECT_EQ(status_of("bench --quick --output " + dir + "/bench.json --data " + CONTACTMG_DATA_DIR +
                      " --set mesh.node_ordering=sideways"),
            2);
  std::ifstream in(dir + "/bench.json");
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("mesh.node_ordering=sideways"), std::string::npos);
  std::size_t cases = 0, bad = 0;
  for (std::size_t p = json.find("\"status\""); p != std::string::npos; p = json.find("\"status\"", p + 1)) {
    ++cases;
    if (json.compare(json.find_first_not_of(": ", p + 8), 1, "2") == 0) ++bad;
  }
  EXPECT_GE(cases, 10u);
  EXPECT_EQ(bad, cases);
  std::filesystem::remove_all(dir);
}
