// The `contactmg` command line's exit-status contract (README): 0 success,
// 1 not converged, 2 bad input — usage errors included (a missing argument,
// an unknown option or subcommand), 3 other errors; --help is success.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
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
}

TEST(CommandLine, HelpIsSuccess) {
  EXPECT_EQ(status_of("--help"), 0);
  EXPECT_EQ(status_of("run --help"), 0);
}

}  // namespace
