// BackgroundWriter: jobs run in order on a thread other than the caller's, wait() returns once
// they all ran, an exception reaches the caller at the next submit() or wait(), and the
// destructor waits for the jobs still queued. A job runs without anyone waiting for it, whether
// the thread is looking at its queue by itself (soon after a job) or sleeping (long after).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <stdexcept>
#include <thread>
#include <vector>

#include "io/background_writer.h"

namespace pipelay {
namespace {

TEST(BackgroundWriter, RunsJobsInOrderOnItsOwnThread) {
  BackgroundWriter writer;
  std::vector<int> order;  // written by the background thread only, read after wait()
  std::atomic<int> elsewhere{0};
  const std::thread::id caller = std::this_thread::get_id();
  for (int i = 0; i < 100; ++i)
    writer.submit([&, i] {
      // The first job is still running when the others are queued: they wait their turn.
      if (i == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      order.push_back(i);
      if (std::this_thread::get_id() != caller) ++elsewhere;
    });
  writer.wait();
  ASSERT_EQ(order.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(order[i], i);
  EXPECT_EQ(elsewhere, 100);
  EXPECT_EQ(writer.jobsRun(), 100);
  EXPECT_GE(writer.jobSeconds(), 0.02);  // the first job's sleep
}

// Until `done` is set, or ten seconds (a busy machine may be slow to schedule the thread).
bool eventually(const std::atomic<bool>& done) {
  const auto giveUp = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!done && std::chrono::steady_clock::now() < giveUp)
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  return done;
}

TEST(BackgroundWriter, RunsAJobNobodyWaitsForWhetherItsThreadPollsOrSleeps) {
  BackgroundWriter writer;
  for (const auto pause : {std::chrono::milliseconds(0), BackgroundWriter::kPoll * 3,
                           BackgroundWriter::kBusySpell * 2}) {
    std::this_thread::sleep_for(pause);  // kBusySpell * 2: past the polling, the thread sleeps
    std::atomic<bool> ran{false};
    writer.submit([&] { ran = true; });  // fewer than kWakeAt queued: no wake-up but the sleeper's
    EXPECT_TRUE(eventually(ran)) << "after a pause of " << pause.count() << " ms";
  }
  writer.wait();  // the count moves on after a job returns
  EXPECT_EQ(writer.jobsRun(), 3);
}

TEST(BackgroundWriter, AJobsExceptionReachesTheCallerOnceAndTheOtherJobsStillRun) {
  BackgroundWriter writer;
  std::atomic<int> ran{0};
  // The failing job waits until the second is queued: a submit after the failure would rethrow it
  // (as the end of this test checks), so without the gate the second submit raced the first job.
  std::promise<void> queued;
  std::shared_future<void> gate = queued.get_future().share();
  writer.submit([gate] {
    gate.wait();
    throw std::runtime_error("disk full");
  });
  writer.submit([&] { ++ran; });
  queued.set_value();
  try {
    writer.wait();
    ADD_FAILURE() << "wait() did not rethrow the job's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "disk full");
  }
  EXPECT_EQ(ran, 1);
  EXPECT_NO_THROW(writer.wait());  // reported once

  writer.submit([] { throw std::runtime_error("second"); });
  // The next submit reports it (after the failed job ran: it waits for nothing, so poll).
  bool thrown = false;
  const auto giveUp = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!thrown && std::chrono::steady_clock::now() < giveUp) {
    try {
      writer.submit([] {});
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "second");
      thrown = true;
    }
  }
  EXPECT_TRUE(thrown);
}

TEST(BackgroundWriter, DestructorWaitsForQueuedJobs) {
  std::atomic<int> ran{0};
  {
    BackgroundWriter writer;
    for (int i = 0; i < 10; ++i)
      writer.submit([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        ++ran;
      });
  }
  EXPECT_EQ(ran, 10);
}

}  // namespace
}  // namespace pipelay
