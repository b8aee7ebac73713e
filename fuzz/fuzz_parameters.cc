// libFuzzer harness: a `contactmg run` parameter file with --set overrides,
// read into a RunConfig (apps/run_config.cc over apps/parameters.cc), and
// the printed effective configuration read back.
//
// Input: the TOML text, optionally followed by a line "#%set" and one
// override "section.key=value" per line. Accepted failure: InputError.
#include <string>
#include <string_view>
#include <vector>

#include "apps/run_config.hh"
#include "fuzz_input.hh"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view marker = "\n#%set\n";
  const std::size_t split = in.find(marker);
  std::vector<std::string> overrides;
  if (split != std::string_view::npos) {
    std::string_view rest = in.substr(split + marker.size());
    while (!rest.empty()) {
      const std::size_t eol = rest.find('\n');
      overrides.emplace_back(rest.substr(0, eol));
      rest = eol == std::string_view::npos ? std::string_view() : rest.substr(eol + 1);
    }
  }
  const std::string file = cmg::fuzz::scratch_file(in.substr(0, split), ".toml");
  std::string printed;
  cmg::fuzz::expect_clean<cmg::apps::InputError>("parameters", [&] {
    const cmg::apps::RunConfig config = cmg::apps::read_run_config(file, overrides);
    printed = cmg::apps::config_file_text(config);
  });
  if (!printed.empty()) {
    // --print-config promises a file that reads back: no error allowed at all.
    const std::string again = cmg::fuzz::scratch_file(printed, ".toml");
    try {
      cmg::apps::read_run_config(again, {});
    } catch (...) {
      cmg::fuzz::unexpected_exception("parameters (the printed configuration read back)");
    }
  }
  return 0;
}
