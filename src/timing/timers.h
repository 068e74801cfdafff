// Where a run's time goes: named wall-clock accumulators (per module, linear solver, output, ...),
// printed as a table at the end of every run so that each effect shows what it costs.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#if defined(__x86_64__)
#include <x86intrin.h>
#endif

namespace pipelay {

// The clock of the timers read at every evaluation: the processor's time-stamp counter (10.6 ns a
// reading on the EPYC sandbox, against 26.6 ns for steady_clock, some 70 readings per J-lay time
// step), in ticks that secondsPerTick() turns into seconds. x86-64 processors of the last fifteen
// years count it at a constant rate in every power state (constant_tsc, nonstop_tsc); elsewhere it
// is steady_clock in nanoseconds.
struct TickClock {
  static std::uint64_t now() {
#if defined(__x86_64__)
    return __rdtsc();
#else
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch()).count();
#endif
  }
  // Seconds per tick, measured against steady_clock from the program's start to this call: to a
  // part in 10^5 after 10 ms (both clocks read to ~30 ns), when the timers report.
  static double secondsPerTick();
};

class Timers {
 public:
  // Cache-line aligned: two threads update different entries at the same time (see entry()).
  struct alignas(64) Entry {
    double seconds = 0;       // timed in seconds (add())
    std::uint64_t ticks = 0;  // timed by TickClock (ScopedTimer, the assembly's module times)
    long long calls = 0;
    double totalSeconds() const { return seconds + ticks * TickClock::secondsPerTick(); }
  };
  void add(const std::string& name, double seconds, long long calls = 1) {
    Entry& e = entry(name);
    e.seconds += seconds;
    e.calls += calls;
  }
  // The accumulator of one timer, created at zero: its address stays valid for the Timers'
  // lifetime, so code timed at every evaluation looks it up once, not by name at every call. Two
  // threads may update different entries at the same time (not create them).
  Entry& entry(const std::string& name) { return entries_[name]; }
  const std::map<std::string, Entry>& entries() const { return entries_; }
  // "label: value unit" lines, one per timer, with the share of `totalSeconds`.
  std::string report(double totalSeconds) const;

 private:
  std::map<std::string, Entry> entries_;
};

// Adds the time from construction to destruction to one timer.
class ScopedTimer {
 public:
  ScopedTimer(Timers& timers, const std::string& name) : ScopedTimer(timers.entry(name)) {}
  explicit ScopedTimer(Timers::Entry& entry) : entry_(entry), start_(TickClock::now()) {}
  ~ScopedTimer() {
    entry_.ticks += TickClock::now() - start_;
    ++entry_.calls;
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  Timers::Entry& entry_;
  std::uint64_t start_;
};

}  // namespace pipelay
