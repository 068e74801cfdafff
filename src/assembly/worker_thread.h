// A second thread that takes one task at a time off its owner while the owner works on something
// else: the half of a model evaluation that StaticProblem hands to the machine's second core.
//
// A time step of the paper's J-lay evaluates the model every ~60 us, each evaluation a few tens of
// microseconds: waking a sleeping thread through the kernel costs about as much, so the worker
// spins (with the CPU's pause hint) for a while after each task and only then sleeps. On a machine
// whose cores are busy with other processes the worker may not run for milliseconds: when the
// owner comes for the result of a task the worker has not begun, it runs the task itself. (A worker
// descheduled in the middle of a task still makes the owner wait.)
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

#include "module.h"

namespace pipelay {

class WorkerThread {
 public:
  WorkerThread();
  ~WorkerThread();
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  // Offers `task` to the worker; it must stay alive until finish() returns. One task at a time.
  void start(const std::function<void()>& task);
  // Returns once the task has run: here, when the worker has not begun it, else on the worker.
  // Rethrows what it threw.
  void finish();
  // Returns once the task is out of the way: it never runs when the worker has not begun it, else
  // this waits for the worker (and drops what the task threw). For an owner whose own half failed.
  void cancel();

 private:
  void loop();
  // True for the one thread that gets to run task `id`.
  bool claim(unsigned id);
  // Until the worker has run task `id`; returns what it threw.
  std::exception_ptr waitForWorker(unsigned id);

  const std::function<void()>* task_ = nullptr;
  std::exception_ptr error_;
  // Tasks are numbered 1, 2, ...: the last offered, claimed (to run) and run by the worker.
  std::atomic<unsigned> requested_{0}, claimed_{0}, finished_{0};
  std::atomic<bool> sleeping_{false}, stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread thread_;
};

// Loops split between a worker and its owner (ParallelRanges): the first half of a range on the
// calling thread while the worker takes the second (or the caller, when the worker has not begun
// it). Each index runs the same code on either thread, so the results do not depend on which.
class WorkerRanges : public ParallelRanges {
 public:
  explicit WorkerRanges(WorkerThread& worker) : worker_(worker) {}
  void run(int count, const std::function<void(int begin, int end)>& body) const override;

 private:
  WorkerThread& worker_;
};

}  // namespace pipelay
