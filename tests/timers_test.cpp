// The run's timers: the time-stamp counter's ticks turn into the seconds steady_clock measures.
#include <gtest/gtest.h>

#include <chrono>

#include "timing/timers.h"

namespace pipelay {
namespace {

TEST(Timers, TickClockSecondsAgreeWithSteadyClock) {
  // A ScopedTimer around 30 ms of work, bracketed by steady_clock inside its scope and outside
  // it: its seconds lie between the two, to the calibration's accuracy (a part in 10^4 here: the
  // test binary has run for more than 30 ms when the timer reports). Not a wall-time assertion:
  // the clocks measure the same interval, however long it takes; a preemption only widens the
  // outer bracket.
  Timers timers;
  using Clock = std::chrono::steady_clock;
  const auto outerStart = Clock::now();
  Clock::time_point innerStart, innerEnd;
  {
    ScopedTimer timer(timers, "work");
    innerStart = Clock::now();
    volatile double x = 0;
    while (Clock::now() - innerStart < std::chrono::milliseconds(30)) x = x + 1;
    innerEnd = Clock::now();
  }
  const auto outerEnd = Clock::now();
  const double inner = std::chrono::duration<double>(innerEnd - innerStart).count();
  const double outer = std::chrono::duration<double>(outerEnd - outerStart).count();
  const Timers::Entry& e = timers.entries().at("work");
  EXPECT_EQ(e.calls, 1);
  EXPECT_GT(e.ticks, 0u);
  EXPECT_GE(e.totalSeconds(), inner * (1 - 1e-4));
  EXPECT_LE(e.totalSeconds(), outer * (1 + 1e-4));
  // Seconds added as seconds stay as they are.
  timers.add("added", 0.25, 2);
  EXPECT_EQ(timers.entries().at("added").totalSeconds(), 0.25);
}

}  // namespace
}  // namespace pipelay
