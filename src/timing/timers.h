// Where a run's time goes: named wall-clock accumulators (per module, linear solver, output, ...),
// printed as a table at the end of every run so that each effect shows what it costs.
#pragma once

#include <chrono>
#include <map>
#include <string>

namespace pipelay {

class Timers {
 public:
  // Cache-line aligned: two threads update different entries at the same time (see entry()).
  struct alignas(64) Entry {
    double seconds = 0;
    long long calls = 0;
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
  explicit ScopedTimer(Timers::Entry& entry)
      : entry_(entry), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    entry_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    ++entry_.calls;
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  Timers::Entry& entry_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace pipelay
