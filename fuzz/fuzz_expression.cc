// libFuzzer harness: an expression string of a parameter file (muParser
// syntax in x, y, z, t; contact/expression.cc), parsed, copied, evaluated.
// Accepted failure: std::runtime_error (the documented parse/evaluation error).
#include <stdexcept>
#include <string>

#include "contact/expression.hh"
#include "fuzz_input.hh"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  cmg::fuzz::expect_clean<std::runtime_error>("expression", [&] {
    const cmg::contact::Expression e(text);
    const cmg::contact::Expression copy = e;  // re-parses
    volatile double sink = 0;
    for (double p : {0.0, 1.0, -0.5, 1e-3}) sink = sink + e(p, 2 * p, -p, p) + copy(p, p, p);
    cmg::contact::Expression moved = std::move(copy);
    sink = sink + moved(1, 1, 1);
  });
  return 0;
}
