#include "io/background_writer.h"

#include <chrono>
#include <utility>

#include "timing/cpu_placement.h"

namespace pipelay {

BackgroundWriter::~BackgroundWriter() {
  changed_.notify_all();  // the queued jobs now, not at the thread's next look
  {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return jobs_.empty() && !busy_; });
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void BackgroundWriter::submit(std::function<void()> job) {
  bool wake = false;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    rethrowError();
    // The thread first: should it fail to start, no job is left queued that nothing would run.
    if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
    // Each job holds a copy of a state: a bounded queue bounds the memory when the disk is slow.
    changed_.wait(lock, [this] { return jobs_.size() < kMaxQueued; });
    jobs_.push_back(std::move(job));
    wake = sleeping_ || jobs_.size() >= kWakeAt;
  }
  if (wake) changed_.notify_all();
}

void BackgroundWriter::wait() {
  changed_.notify_all();  // the queued jobs now, not at the thread's next look
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return jobs_.empty() && !busy_; });
  rethrowError();
}

long long BackgroundWriter::jobsRun() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return jobsRun_;
}

double BackgroundWriter::jobSeconds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return jobSeconds_;
}

void BackgroundWriter::rethrowError() {
  if (!error_) return;
  std::exception_ptr error = std::exchange(error_, nullptr);
  std::rethrow_exception(error);
}

void BackgroundWriter::run() {
  placeBackgroundThread();  // not only on the solver's CPU, whose pin it inherits
  std::unique_lock<std::mutex> lock(mutex_);
  const auto ready = [this] { return stop_ || !jobs_.empty(); };
  auto lastJob = std::chrono::steady_clock::now();
  for (;;) {
    if (std::chrono::steady_clock::now() - lastJob < kBusySpell) {
      if (!changed_.wait_for(lock, kPoll, ready)) continue;
    } else {
      sleeping_ = true;
      changed_.wait(lock, ready);
      sleeping_ = false;
    }
    if (jobs_.empty()) return;  // stop_, nothing left
    std::function<void()> job = std::move(jobs_.front());
    jobs_.pop_front();
    busy_ = true;
    lock.unlock();
    std::exception_ptr failure;
    const auto start = std::chrono::steady_clock::now();
    try {
      job();
    } catch (...) {
      failure = std::current_exception();
    }
    const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
    lock.lock();
    busy_ = false;
    ++jobsRun_;
    jobSeconds_ += took.count();
    if (failure && !error_) error_ = failure;
    lastJob = std::chrono::steady_clock::now();
    changed_.notify_all();
  }
}

}  // namespace pipelay
