// Where the solver's thread runs (timing/cpu_placement.h): the probe's choice, the pins it sets,
// and where the threads started after it go. Pinning changes the calling thread and the process's
// placement state for good, so each case that pins runs in a child process of its own (a death
// test that exits with 0 when every check held).
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>
#include <vector>

#include "timing/cpu_placement.h"

namespace pipelay {
namespace {

std::vector<int> allowedCpus() {
  cpu_set_t set;
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu)
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  return cpus;
}

// The CPUs the calling thread may run on.
std::vector<int> threadCpus() {
  cpu_set_t set;
  std::vector<int> cpus;
  if (pthread_getaffinity_np(pthread_self(), sizeof set, &set) != 0) return cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu)
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  return cpus;
}

void spin(std::chrono::microseconds time) {
  const auto end = std::chrono::steady_clock::now() + time;
  while (std::chrono::steady_clock::now() < end) {
  }
}

TEST(CpuPlacement, FastestIsTheSmallestProbeTimeAndTheFirstOfEqualOnes) {
  EXPECT_EQ(fastestCpu({3e-6, 1e-6, 2e-6}), 1);
  EXPECT_EQ(fastestCpu({1e-6, 1e-6}), 0);
  EXPECT_EQ(fastestCpu({5e-6}), 0);
}

TEST(CpuPlacement, RequestsOtherThanAutoAnyOrAnAllowedCpuAreRefused) {
  const auto probe = [] {};
  EXPECT_THROW(placeSolverThread("fast", probe), std::invalid_argument);
  EXPECT_THROW(placeSolverThread("-1", probe), std::invalid_argument);
  EXPECT_THROW(placeSolverThread("1x", probe), std::invalid_argument);
  EXPECT_THROW(placeSolverThread(std::to_string(CPU_SETSIZE), probe), std::invalid_argument);
  const CpuPlacement any = placeSolverThread("any", probe);
  EXPECT_EQ(any.solverCpu, -1);
  EXPECT_EQ(any.reason, "--cpu any");
  EXPECT_EQ(threadCpus(), allowedCpus());  // nothing pinned
}

// A probe 8 times slower on the first CPU than on the others: "auto" must put the solver on the
// second (the first of the equally fast ones), pin it there alone, and send a second evaluation
// thread to every other CPU and a writer back to all of them. Exits with the first check that
// failed (0: none).
[[noreturn]] void placeByProbe(const std::vector<int>& cpus) {
  const auto probe = [&cpus] {
    spin(std::chrono::microseconds(sched_getcpu() == cpus[0] ? 400 : 50));
  };
  const CpuPlacement p = placeSolverThread("auto", probe);
  if (p.solverCpu != cpus[1] || p.probeSeconds.size() != cpus.size()) std::exit(1);
  if (!(p.probeSeconds[0] > 4 * p.probeSeconds[1])) std::exit(2);
  if (threadCpus() != std::vector<int>{cpus[1]} || sched_getcpu() != cpus[1]) std::exit(3);
  std::vector<int> others = cpus;
  others.erase(others.begin() + 1);
  std::vector<int> evaluation, writer;
  std::thread([&evaluation] {
    placeEvaluationThread();
    evaluation = threadCpus();
  }).join();
  std::thread([&writer] {
    placeBackgroundThread();
    writer = threadCpus();
  }).join();
  if (evaluation != others) std::exit(4);
  if (writer != cpus) std::exit(5);
  std::exit(0);
}

TEST(CpuPlacement, AutoPinsTheSolverToTheCpuWhereTheProbeRanFastest) {
  const std::vector<int> cpus = allowedCpus();
  if (cpus.size() < 2) GTEST_SKIP() << "needs two CPUs";
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(placeByProbe(cpus), ::testing::ExitedWithCode(0), "");
}

// "--cpu N": pinned to N, the probe not run.
[[noreturn]] void placeOnCpu(int cpu) {
  bool probed = false;
  const CpuPlacement p = placeSolverThread(std::to_string(cpu), [&probed] { probed = true; });
  if (p.solverCpu != cpu || probed || !p.probeSeconds.empty()) std::exit(1);
  if (threadCpus() != std::vector<int>{cpu}) std::exit(2);
  std::exit(0);
}

TEST(CpuPlacement, ACpuNumberPinsTheSolverThereWithoutProbing) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(placeOnCpu(allowedCpus().back()), ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace pipelay
