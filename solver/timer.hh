// Wall-clock seconds since a time point: the one helper every phase timing
// of ContactMG uses (steady clock, so that it never runs backwards).
#pragma once

#include <chrono>

namespace cmg::solver {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace cmg::solver
