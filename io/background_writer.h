// Runs jobs (each formats and writes a file: ParaView frames, checkpoints) one after another on a
// thread of its own, so that a time stepping loop does not wait for the formatting and the file
// system: the J-lay's 180 ParaView frames took a tenth of its time stepping on the solver's thread.
//
// Jobs run in the order they were submitted. The first job that throws stops none of the others;
// its exception is rethrown by the next submit() or wait(), so an output failure still ends the
// run, one frame later at most. The destructor waits for every job and drops an error nobody asked
// for (a stage that failed is already being reported).
//
// The owner does not pay for waking the thread while a stage streams jobs to it: for kBusySpell
// after a job the thread looks at its queue every kPoll by itself, and submit() wakes it only
// when it sleeps for longer or kWakeAt jobs wait. On the 2-core VM a wake-up (a futex call and an
// interrupt to the other CPU) cost the submitting thread 20-27 us, 3 % of the J-lay's time
// stepping with a frame every 10 steps.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace pipelay {

class BackgroundWriter {
 public:
  BackgroundWriter() = default;
  ~BackgroundWriter();
  BackgroundWriter(const BackgroundWriter&) = delete;
  BackgroundWriter& operator=(const BackgroundWriter&) = delete;

  // Queues `job` (waiting while kMaxQueued are queued); the thread starts with the first one.
  void submit(std::function<void()> job);
  static constexpr size_t kMaxQueued = 8;
  static constexpr size_t kWakeAt = kMaxQueued / 2;
  static constexpr std::chrono::milliseconds kPoll{1}, kBusySpell{200};
  // Returns once every job submitted so far has run; rethrows the first error among them.
  void wait();
  // Jobs run so far and the time they took (on the background thread), s.
  long long jobsRun() const;
  double jobSeconds() const;

 private:
  void run();
  void rethrowError();  // with mutex_ held

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::function<void()>> jobs_;
  bool busy_ = false;  // a job is running
  bool stop_ = false;
  bool sleeping_ = false;  // the thread waits without looking again by itself: submit() wakes it
  std::exception_ptr error_;
  long long jobsRun_ = 0;
  double jobSeconds_ = 0;
  std::thread thread_;
};

}  // namespace pipelay
