// The solution files of `contactmg compare --reference` (apps/solution_file.cc):
// round trip, and every malformed file an InputError naming the file before
// anything is allocated (fuzz/fuzz_solution.cc found the unchecked sizes).
#include <gtest/gtest.h>
#include <unistd.h>  // getpid

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "apps/parameters.hh"
#include "apps/solution_file.hh"

using cmg::apps::InputError;
using cmg::apps::read_solutions;
using cmg::apps::write_solutions;

namespace {

std::string scratch(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("contactmg_test_solution_file_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// A file of the format's header and the given 64-bit words and doubles.
std::string write_raw(const std::string& name, const std::vector<std::int64_t>& words,
                      const std::vector<double>& values = {}) {
  const std::string file = scratch(name);
  std::ofstream out(file, std::ios::binary);
  out.write("CMGSOL2\0", 8);
  for (std::int64_t w : words) out.write(reinterpret_cast<const char*>(&w), sizeof w);
  for (double v : values) out.write(reinterpret_cast<const char*>(&v), sizeof v);
  return file;
}

void expect_input_error(const std::string& file, const std::string& part) {
  try {
    read_solutions(file);
    FAIL() << "no error for " << file;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find(part), std::string::npos) << what;
  }
}

}  // namespace

TEST(SolutionFile, RoundTrip) {
  cmg::solver::Vector a(3), b(0);
  a << 1.0, -2.5, 1e-300;
  const std::string file = scratch("round_trip.sol");
  write_solutions(file, {{0, a}, {2, b}});
  const auto read = read_solutions(file);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read.at(0), a);
  EXPECT_EQ(read.at(2).size(), 0);
}

// The fingerprints of the meshes travel with the solutions; a level without
// one reads as 0 (not recorded).
TEST(SolutionFile, MeshFingerprintsRoundTrip) {
  cmg::solver::Vector a(2);
  a << 1.0, 2.0;
  const std::string file = scratch("fingerprints.sol");
  write_solutions(file, {{0, a}, {1, a}}, {{1, 0x1234567890abcdefull}});
  std::map<int, std::uint64_t> meshes;
  const auto read = read_solutions(file, &meshes);
  EXPECT_EQ(read.at(1), a);
  EXPECT_EQ(meshes.at(0), 0u);
  EXPECT_EQ(meshes.at(1), 0x1234567890abcdefull);
  // A mesh and its renumbered copy differ.
  cmg::grid::Mesh m;
  m.nodes = {{0, 0, 0}, {1, 0, 0}};
  const std::uint64_t before = cmg::apps::mesh_fingerprint(m);
  std::swap(m.nodes[0], m.nodes[1]);
  EXPECT_NE(cmg::apps::mesh_fingerprint(m), before);
  EXPECT_NE(before, 0u);
}

// A file of the format before the fingerprints says so.
TEST(SolutionFile, TheFormatBeforeTheFingerprintsIsRefusedByName) {
  const std::string file = scratch("old.sol");
  std::ofstream(file, std::ios::binary).write("CMGSOL1\0\0\0\0\0\0\0\0\0", 16);
  expect_input_error(file, "older ContactMG");
}

TEST(SolutionFile, EmptyFileOfNoLevels) { EXPECT_TRUE(read_solutions(write_raw("none.sol", {0})).empty()); }

// Issue class 11: a header claiming 2^33 values ended in std::bad_alloc.
TEST(SolutionFile, SizeBeyondTheFileIsAnInputError) {
  expect_input_error(write_raw("huge.sol", {1, 0, std::int64_t(1) << 33, 0}, {1.0, 2.0}), "claims 8589934592 values");
  expect_input_error(write_raw("one_too_many.sol", {1, 0, 3, 0}, {1.0, 2.0}), "claims 3 values");
  expect_input_error(write_raw("negative_size.sol", {1, 0, -1, 0}), "claims -1 values");
}

TEST(SolutionFile, LevelCountBeyondTheFileIsAnInputError) {
  expect_input_error(write_raw("many_levels.sol", {std::int64_t(1) << 60, 0, 0}), "levels in a file of");
  expect_input_error(write_raw("negative_count.sol", {-1}), "levels in a file of");
}

// The input fuzz_solution first stopped at (out of memory): a level count of about 2^48.
TEST(SolutionFile, FuzzerOutOfMemoryInput) {
  const std::string file = scratch("fuzz_oom.sol");
  const unsigned char bytes[] = {0x43, 0x4d, 0x47, 0x53, 0x4f, 0x4c, 0x32, 0x0,  0x1,  0x0,  0x0,  0x0, 0xc3,
                                 0x0,  0x1,  0x0,  0x0,  0x0,  0x0,  0x0,  0x0,  0x0,  0x0,  0x0,  0x0, 0x0,
                                 0xf0, 0x3f, 0x0,  0x0,  0x0,  0x0,  0x0,  0xff, 0xff, 0xff, 0xff, 0x0, 0x0,
                                 0x0,  0x0,  0x0,  0x0,  0x0,  0x3,  0x0,  0x0,  0x0,  0x0,  0x67, 0x0, 0x0,
                                 0x0,  0x0,  0x0,  0x0,  0x0,  0x0,  0x0,  0xf0, 0x3f, 0x0,  0x0,  0x0, 0x0,
                                 0x0,  0x0,  0x0,  0x40, 0x0,  0x0,  0x0,  0x0,  0x0,  0x0,  0x8,  0x40};
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes), sizeof bytes);
  expect_input_error(file, "malformed solution file");
}

TEST(SolutionFile, MalformedEntriesAreInputErrors) {
  expect_input_error(write_raw("truncated.sol", {2, 0, 1, 0}, {1.0, 5.0}), "truncated");
  expect_input_error(write_raw("trailing.sol", {1, 0, 1, 0}, {1.0, 2.0}), "8 bytes after the last level");
  expect_input_error(write_raw("negative_level.sol", {1, -3, 0, 0}), "level -3");
  expect_input_error(write_raw("wide_level.sol", {1, std::int64_t(1) << 32, 0, 0}), "level 4294967296");
  expect_input_error(write_raw("twice.sol", {2, 1, 0, 0, 1, 0, 0}), "level 1 twice");
  expect_input_error(write_raw("no_count.sol", {}), "no level count");
  expect_input_error(scratch("missing.sol"), "cannot open");
}
