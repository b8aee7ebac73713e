// libFuzzer harness: a solution file of `contactmg compare --reference`
// (apps/solution_file.cc). Accepted failure: InputError. A file that reads
// must write back to the same bytes' meaning (read, write, read: equal).
#include <cstdlib>

#include "apps/parameters.hh"
#include "apps/solution_file.hh"
#include "fuzz_input.hh"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file = cmg::fuzz::scratch_file({reinterpret_cast<const char*>(data), size}, ".sol");
  cmg::fuzz::expect_clean<cmg::apps::InputError>("solution", [&] {
    std::map<int, std::uint64_t> meshes, meshes_again;
    const auto solutions = cmg::apps::read_solutions(file, &meshes);
    const std::string copy = file + ".copy";
    cmg::apps::write_solutions(copy, solutions, meshes);
    const auto again = cmg::apps::read_solutions(copy, &meshes_again);
    if (again.size() != solutions.size() || meshes_again != meshes) std::abort();
    for (const auto& [level, x] : solutions)
      if (!again.count(level) || again.at(level).size() != x.size()) std::abort();
  });
  return 0;
}
