#include "timing/timers.h"

#include <cstdio>

namespace pipelay {

std::string Timers::report(double total) const {
  std::string out;
  char line[256];
  for (const auto& [name, e] : entries_) {
    if (e.calls == 0) continue;  // looked up ahead (Timers::entry), never run
    std::snprintf(line, sizeof line, "time %s: %.6f s (%lld calls, %.1f %%)\n", name.c_str(),
                  e.seconds, e.calls, total > 0 ? 100.0 * e.seconds / total : 0.0);
    out += line;
  }
  return out;
}

}  // namespace pipelay
