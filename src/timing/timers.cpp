#include "timing/timers.h"

#include <cstdio>

namespace pipelay {

namespace {

// Both clocks at the program's start (static initialisation).
struct ClockPair {
  std::uint64_t ticks = TickClock::now();
  std::chrono::steady_clock::time_point time = std::chrono::steady_clock::now();
};
const ClockPair kStart;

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
