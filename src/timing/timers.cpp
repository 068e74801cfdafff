#include "timing/timers.h"

#include <cstdio>

namespace pipelay {

namespace {

// Both clocks at one instant: the tick count between two steady_clock readings, the tightest
// bracket of three (a thread preempted between the readings would skew the calibration by the
// time it lost).
struct ClockPair {
  std::uint64_t ticks = 0;
  std::chrono::steady_clock::time_point time;
  ClockPair() {
    std::chrono::steady_clock::duration best = std::chrono::hours(1);
    for (int attempt = 0; attempt < 3; ++attempt) {
      const auto before = std::chrono::steady_clock::now();
      const std::uint64_t t = TickClock::now();
      const auto after = std::chrono::steady_clock::now();
      if (after - before >= best) continue;
      best = after - before;
      ticks = t;
      time = before + (after - before) / 2;
    }
  }
};
const ClockPair kStart;  // at the program's start (static initialisation)

}  // namespace

double TickClock::secondsPerTick() {
#if defined(__x86_64__)
  const ClockPair now;
  const std::uint64_t ticks = now.ticks - kStart.ticks;
  return ticks > 0 ? std::chrono::duration<double>(now.time - kStart.time).count() / ticks : 0.0;
#else
  return 1e-9;
#endif
}

std::string Timers::report(double total) const {
  std::string out;
  char line[256];
  for (const auto& [name, e] : entries_) {
    if (e.calls == 0) continue;  // looked up ahead (Timers::entry), never run
    const double seconds = e.totalSeconds();
    std::snprintf(line, sizeof line, "time %s: %.6f s (%lld calls, %.1f %%)\n", name.c_str(),
                  seconds, e.calls, total > 0 ? 100.0 * seconds / total : 0.0);
    out += line;
  }
  return out;
}

}  // namespace pipelay
