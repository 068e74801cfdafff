#include "assembly/worker_thread.h"

#include <chrono>
#include <utility>

#include "timing/cpu_placement.h"

namespace pipelay {

namespace {

using Clock = std::chrono::steady_clock;

// How long the worker spins for its next task before it sleeps: longer than the gaps between a
// time step's evaluations (a linear solve, a step's bookkeeping: tens of microseconds), shorter
// than anything a user would notice as a busy core after a run.
constexpr auto kSpinTime = std::chrono::microseconds(300);
// A spinning thread looks at the clock (the worker) or yields the core (the owner, waiting for a
// task the worker runs) once every this many pause instructions (~1 us).
constexpr unsigned kChecksPerClockRead = 64, kChecksPerYield = 64;

inline void pause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

}  // namespace

WorkerThread::WorkerThread() : thread_([this] { loop(); }) {}

WorkerThread::~WorkerThread() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void WorkerThread::start(const std::function<void()>& task) {
  task_ = &task;
  // Sequentially consistent, like the worker's store to sleeping_ and its load of requested_:
  // either the worker sees this request before it sleeps, or this sees it sleeping and wakes it.
  requested_.fetch_add(1);
  if (sleeping_.load()) {
    std::lock_guard<std::mutex> lock(mutex_);
    wake_.notify_one();
  }
}

bool WorkerThread::claim(unsigned id) {
  unsigned previous = id - 1;
  return claimed_.compare_exchange_strong(previous, id);
}

void WorkerThread::finish() {
  const unsigned id = requested_.load();
  if (claim(id)) {  // the worker has not begun it
    const std::function<void()>* task = task_;
    task_ = nullptr;
    (*task)();
    return;
  }
  if (const std::exception_ptr error = waitForWorker(id)) std::rethrow_exception(error);
}

void WorkerThread::cancel() {
  const unsigned id = requested_.load();
  if (claim(id))  // the worker has not begun it: it never will
    task_ = nullptr;
  else
    waitForWorker(id);
}

std::exception_ptr WorkerThread::waitForWorker(unsigned id) {
  for (unsigned checks = 1; finished_.load() != id; ++checks) {
    pause();
    if (checks % kChecksPerYield == 0) std::this_thread::yield();
  }
  task_ = nullptr;
  return std::exchange(error_, nullptr);
}

void WorkerThread::loop() {
  placeEvaluationThread();  // off the solver's CPU, when it has one of its own
  unsigned seen = 0;
  for (;;) {
    const Clock::time_point sleepAt = Clock::now() + kSpinTime;
    // No sched_yield here: on a busy machine it hands the core to another process for a whole
    // time slice, and the owner would run most tasks itself.
    for (unsigned checks = 1; requested_.load() == seen && !stop_.load(); ++checks) {
      pause();
      if (checks % kChecksPerClockRead != 0 || Clock::now() < sleepAt) continue;
      std::unique_lock<std::mutex> lock(mutex_);
      sleeping_ = true;
      wake_.wait(lock, [&] { return requested_.load() != seen || stop_.load(); });
      sleeping_ = false;
    }
    if (requested_.load() == seen) return;  // stopped with nothing to do
    seen = requested_.load();
    if (!claim(seen)) continue;  // its owner ran it
    try {
      (*task_)();
    } catch (...) {
      error_ = std::current_exception();
    }
    finished_.store(seen);
  }
}

void WorkerRanges::run(int count, const std::function<void(int, int)>& body) const {
  const int half = count / 2;
  if (half == 0) return body(0, count);
  struct Range {
    const std::function<void(int, int)>& body;
    int begin, end;
  } second{body, half, count};
  // One pointer: small enough for std::function to hold without allocating.
  const std::function<void()> task = [range = &second] { range->body(range->begin, range->end); };
  worker_.start(task);
  try {
    body(0, half);
  } catch (...) {
    worker_.cancel();
    throw;
  }
  worker_.finish();
}

}  // namespace pipelay
