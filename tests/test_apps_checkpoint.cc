// Checkpoints of large-deformation runs (apps/checkpoint.hh): a state
// written and read back bit for bit, and the checkpoints a restart must
// refuse (truncated, damaged, of another configuration or mesh), each with
// the file and what is wrong. The kill-and-restart run itself is
// tests/restart_test.py.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/checkpoint.hh"
#include "apps/parameters.hh"

using namespace cmg;
using namespace cmg::apps;

namespace {

std::string scratch_dir() {
  const auto d = std::filesystem::temp_directory_path() / ("cmg_checkpoint_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

const char* kConfig =
    "# a comment\n[load]\nsteps = 10                # file:3\n[solver]\ntolerance = 1e-10  # default\n";

contact::LoadPathState some_state() {
  contact::LoadPathState s;
  s.done = 0.30000000000000004;  // 0.1 + 0.2: not a short decimal
  s.increment = 0.1;
  s.radius = 1.0 / 3.0;
  s.u = solver::Vector::LinSpaced(7, -1.0 / 7.0, 5.0 / 3.0);
  s.u[3] = 1e-300;
  contact::LoadStepResult r;
  r.load = 0.1;
  r.outer_iterations = 4;
  r.inner_iterations = 17;
  r.energy = 1.0 / 9.0;
  r.contact_force = {0.0, -0.0, -0.052048412345};
  r.active_nodes = 81;
  s.steps = {r, r};
  return s;
}

std::string error_of(const std::string& dir, const std::string& config, long dofs) {
  try {
    read_checkpoint(dir, 2, config, dofs);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Checkpoint, StateReadBackBitForBit) {
  const std::string dir = scratch_dir();
  const contact::LoadPathState s = some_state();
  write_checkpoint(dir, 2, kConfig, s);
  // Comments and where a setting came from do not count: only the values.
  const std::string moved = "[load]\nsteps = 10   # --set\n[solver]\ntolerance = 1e-10 # file:9\n";
  const contact::LoadPathState r = read_checkpoint(dir, 2, moved, 7);
  EXPECT_EQ(r.done, s.done);
  EXPECT_EQ(r.increment, s.increment);
  EXPECT_EQ(r.radius, s.radius);
  ASSERT_EQ(r.u.size(), 7);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(r.u[i], s.u[i]);
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[1].energy, s.steps[1].energy);
  EXPECT_EQ(r.steps[1].contact_force[2], s.steps[1].contact_force[2]);
  EXPECT_EQ(r.steps[1].inner_iterations, 17);
  EXPECT_EQ(r.steps[1].active_nodes, 81);
  std::filesystem::remove_all(dir);
}

TEST(Checkpoint, RestartsThatDoNotMatchAreRefused) {
  const std::string dir = scratch_dir();
  write_checkpoint(dir, 2, kConfig, some_state());
  std::string e = error_of(dir, "[load]\nsteps = 20\n[solver]\ntolerance = 1e-10\n", 7);
  EXPECT_NE(e.find("another configuration"), std::string::npos) << e;
  EXPECT_NE(e.find("'[load] steps = 10' where this run has '[load] steps = 20'"), std::string::npos) << e;
  e = error_of(dir, kConfig, 8);
  EXPECT_NE(e.find("7 dofs"), std::string::npos) << e;
  EXPECT_NE(e.find("another mesh"), std::string::npos) << e;
  e = error_of(scratch_dir() + "/nothing", kConfig, 7);
  EXPECT_NE(e.find("cannot open the checkpoint"), std::string::npos) << e;
  // Truncated after the state's third value, and a damaged number.
  const std::string file = checkpoint_file(dir, 2);
  std::ifstream in(file);
  std::stringstream whole;
  whole << in.rdbuf();
  const std::string text = whole.str();
  const auto u = text.find("\nu\n");
  ASSERT_NE(u, std::string::npos);
  std::ofstream(file) << text.substr(0, u + 3) << "0x1p-3\n0x1p-2\n0x1p-1\n";
  e = error_of(dir, kConfig, 7);
  EXPECT_NE(e.find("level2.checkpoint:"), std::string::npos) << e;
  EXPECT_NE(e.find("unexpected end of file"), std::string::npos) << e;
  std::string damaged = text;
  damaged.replace(damaged.find("radius ") + 7, 3, "zz");
  std::ofstream(file) << damaged;
  e = error_of(dir, kConfig, 7);
  EXPECT_NE(e.find(":6: malformed checkpoint"), std::string::npos) << e;  // the radius line
  std::filesystem::remove_all(dir);
}

}  // namespace
