// The run's timers: the time-stamp counter's ticks turn into the seconds steady_clock measures.
#include <gtest/gtest.h>

#include <chrono>

#include "timing/timers.h"

namespace pipelay {
namespace {

TEST(Timers, TickClockSecondsAgreeWithSteadyClock) {
  // A ScopedTimer and steady_clock around the same 30 ms of work: the same interval, so the same
  // seconds to the two clocks' reading times (~100 ns) and the calibration's part in 10^5 (the
  // test binary has run for more than 30 ms when the timer reports). Not a wall-time assertion:
  // both clocks measure one interval, whatever it takes.
  Timers timers;
  const auto start = std::chrono::steady_clock::now();
  {
    ScopedTimer timer(timers, "work");
    volatile double x = 0;
    while (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(30)) x = x + 1;
  }
  const double measured =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Timers::Entry& e = timers.entries().at("work");
  EXPECT_EQ(e.calls, 1);
  EXPECT_GT(e.ticks, 0u);
  EXPECT_NEAR(e.totalSeconds(), measured, 1e-3 * measured + 2e-6);
  // Seconds added as seconds stay as they are.
  timers.add("added", 0.25, 2);
  EXPECT_EQ(timers.entries().at("added").totalSeconds(), 0.25);
}

}  // namespace
}  // namespace pipelay
