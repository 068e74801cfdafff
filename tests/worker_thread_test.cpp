// WorkerThread: every task runs exactly once, on the worker or (when the worker has not begun it)
// on its owner, and what a task throws reaches the owner. WorkerRanges: a loop split between the
// two covers every index exactly once.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "assembly/worker_thread.h"

namespace pipelay {
namespace {

// Waits (up to a second: a busy machine may not schedule the worker at once) until `done` is set.
bool waitFor(const std::atomic<bool>& done) {
  const auto giveUp = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (!done && std::chrono::steady_clock::now() < giveUp) std::this_thread::yield();
  return done;
}

TEST(WorkerThread, RunsEveryTaskExactlyOnce) {
  WorkerThread worker;
  long long sum = 0, runs = 0, onWorker = 0;
  int value = 0;
  std::atomic<bool> ran{false};
  const std::thread::id owner = std::this_thread::get_id();
  const std::function<void()> task = [&] {
    sum += value;
    ++runs;
    if (std::this_thread::get_id() != owner) ++onWorker;
    ran = true;
  };
  // Every other task is handed over at once (the owner may take it back), the others are left to
  // the worker, which must run them.
  for (value = 1; value <= 4000; ++value) {
    ran = false;
    worker.start(task);
    if (value % 2 == 0) {
      ASSERT_TRUE(waitFor(ran)) << "task " << value << " never ran";
    }
    worker.finish();
    ASSERT_TRUE(ran);
  }
  EXPECT_EQ(runs, 4000);
  EXPECT_EQ(sum, 4000LL * 4001 / 2);
  EXPECT_GE(onWorker, 2000);
}

TEST(WorkerThread, WakesAfterSleeping) {
  WorkerThread worker;
  std::atomic<bool> ran{false};
  const std::thread::id owner = std::this_thread::get_id();
  bool onWorker = true;
  const std::function<void()> task = [&] {
    onWorker = onWorker && std::this_thread::get_id() != owner;
    ran = true;
  };
  for (int k = 0; k < 3; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // past the spin: the worker sleeps
    ran = false;
    worker.start(task);
    ASSERT_TRUE(waitFor(ran)) << "the worker did not wake";
    worker.finish();
  }
  EXPECT_TRUE(onWorker);
}

TEST(WorkerThread, PassesWhatATaskThrowsToItsOwner) {
  WorkerThread worker;
  const std::function<void()> fails = [] { throw std::domain_error("element left its range"); };
  for (int k = 0; k < 100; ++k) {
    worker.start(fails);
    if (k % 2 == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
    EXPECT_THROW(worker.finish(), std::domain_error);
  }
  int runs = 0;
  const std::function<void()> works = [&] { ++runs; };
  worker.start(works);
  worker.finish();  // a failure leaves nothing behind
  EXPECT_EQ(runs, 1);
}

// cancel(): a task the worker has not begun never runs, one it has begun is waited for and what it
// throws is dropped; either way the worker takes the next task as usual.
TEST(WorkerThread, CancelRunsATaskAtMostOnceAndDropsItsFailure) {
  WorkerThread worker;
  std::atomic<int> runs{0};
  const std::function<void()> fails = [&] {
    ++runs;
    throw std::domain_error("not wanted");
  };
  int cancelled = 0;
  for (int k = 0; k < 100; ++k) {
    const int before = runs;
    // Even k: the worker (awake) gets a head start; odd k: it sleeps (past its spin), and waking
    // it takes longer than the owner's cancel() right after start().
    if (k % 2 == 1) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    worker.start(fails);
    if (k % 2 == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
    EXPECT_NO_THROW(worker.cancel());
    EXPECT_LE(runs - before, 1);
    if (runs == before) ++cancelled;
  }
  // A sleeping worker is not that quick: some tasks must have been dropped unrun.
  EXPECT_GT(cancelled, 0);
  int after = 0;
  const std::function<void()> works = [&] { ++after; };
  worker.start(works);
  worker.finish();
  EXPECT_EQ(after, 1);
}

TEST(WorkerRanges, CoversEveryIndexOnceAndPassesFailuresOn) {
  WorkerThread worker;
  const WorkerRanges ranges(worker);
  for (int count : {0, 1, 2, 3, 21, 1000}) {
    std::vector<int> visits(count, 0);
    ranges.run(count, [&](int begin, int end) {
      ASSERT_LE(0, begin);
      ASSERT_LE(begin, end);
      ASSERT_LE(end, count);
      for (int i = begin; i < end; ++i) ++visits[i];
    });
    for (int i = 0; i < count; ++i) EXPECT_EQ(visits[i], 1) << "index " << i << " of " << count;
  }
  // A failure in either half reaches the caller, and the worker takes the next loop as usual.
  for (int failing : {0, 1}) {
    const auto fails = [&](int begin, int) {
      if ((begin == 0) == (failing == 0)) throw std::domain_error("element left its range");
    };
    EXPECT_THROW(ranges.run(10, fails), std::domain_error);
  }
  std::vector<int> visits(4, 0);
  ranges.run(4, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) ++visits[i];
  });
  EXPECT_EQ(visits, std::vector<int>(4, 1));
}

}  // namespace
}  // namespace pipelay
