// Shared by the libFuzzer harnesses: the input bytes as a scratch file (the
// readers under test take file names), and the one policy of every harness:
// the reader's documented error (its exception type, with a message) is a
// clean rejection; any other exception is a finding, reported and aborted on
// so that libFuzzer saves the input. Crashes, sanitizer reports, timeouts and
// out-of-memory are findings by libFuzzer itself.
#pragma once

#include <unistd.h>  // getpid

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <typeinfo>

namespace cmg::fuzz {

/// A file of this process (pid-named: parallel fuzzers and -fork jobs stay
/// apart) in TMPDIR, holding `bytes`; its name ends in `extension`.
inline std::string scratch_file(std::string_view bytes, const std::string& extension) {
  namespace fs = std::filesystem;
  static const fs::path dir = [] {
    std::error_code ec;
    fs::path d = fs::temp_directory_path(ec) / ("contactmg_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  const fs::path file = dir / ("input" + extension);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", file.c_str());
    std::abort();
  }
  return file.string();
}

/// Report the exception being handled (not of the accepted type) and abort.
[[noreturn]] inline void unexpected_exception(const char* target) {
  try {
    throw;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz %s: unexpected exception %s: %s\n", target, typeid(e).name(), e.what());
  } catch (...) {
    std::fprintf(stderr, "fuzz %s: unexpected exception of a non-std type\n", target);
  }
  std::abort();
}

/// Run `f`; an exception of type `Accepted` (non-empty message) is fine, anything else is a finding.
/// CONTACTMG_FUZZ_VERBOSE set in the environment: print the accepted errors (to see where inputs stop).
template <class Accepted, class F>
void expect_clean(const char* target, F&& f) {
  try {
    f();
  } catch (const Accepted& e) {
    static const bool verbose = std::getenv("CONTACTMG_FUZZ_VERBOSE") != nullptr;
    if (verbose) std::fprintf(stderr, "fuzz %s: rejected: %s\n", target, e.what());
    if (std::string_view(e.what()).empty()) {
      std::fprintf(stderr, "fuzz %s: error without a message\n", target);
      std::abort();
    }
  } catch (...) {
    unexpected_exception(target);
  }
}

}  // namespace cmg::fuzz
