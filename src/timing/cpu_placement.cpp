#include "timing/cpu_placement.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <thread>

namespace pipelay {

namespace {

using Clock = std::chrono::steady_clock;

// What placeSolverThread set for the threads started after it (before any of them, so read
// without a lock: creating a thread orders the write before it): all CPUs the process may use, and
// those but the solver's.
bool solverPlaced = false;
cpu_set_t allowedSet, othersSet;

bool pinCallingThread(const cpu_set_t& set) {
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

bool pinCallingThreadTo(int cpu) {
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  if (!pinCallingThread(one)) return false;
  sched_yield();  // be moved there now
  return true;
}

// The best time of several runs of `work` on the calling thread's CPU, after one to warm it up.
double probeSeconds(const std::function<void()>& work) {
  constexpr int kProbes = 5;
  work();
  double best = 1e300;
  for (int i = 0; i < kProbes; ++i) {
    const auto start = Clock::now();
    work();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - start).count());
  }
  return best;
}

// Processes running right now, this one included (the fourth field of /proc/loadavg: "r/t").
int runningProcesses() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (!f) return 0;
  double load[3];
  int running = 0, total = 0;
  const int read = std::fscanf(f, "%lf %lf %lf %d/%d", &load[0], &load[1], &load[2], &running, &total);
  std::fclose(f);
  return read == 5 ? running : 0;
}

}  // namespace

bool isCpuRequest(const std::string& request) {
  return request == "auto" || request == "any" ||
         (!request.empty() && request.find_first_not_of("0123456789") == std::string::npos);
}

int fastestCpu(const std::vector<double>& probeSeconds) {
  return static_cast<int>(std::min_element(probeSeconds.begin(), probeSeconds.end()) -
                          probeSeconds.begin());
}

std::string reasonNotToPlace(bool underMpi) {
  if (underMpi) return "under mpirun, which binds the ranks";
  // Three looks, 0.1 ms apart: a process that computes is there every time, a passing one is not.
  for (int look = 0; look < 3; ++look) {
    if (runningProcesses() <= 1) return "";
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return "another process is running";
}

CpuPlacement placeSolverThread(const std::string& request, const std::function<void()>& probe) {
  CpuPlacement p;
  cpu_set_t allowed;
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) {
    p.reason = "the CPUs this process may use are unknown";
    return p;
  }
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu)
    if (CPU_ISSET(cpu, &allowed)) p.cpus.push_back(cpu);
  int chosen = -1;
  if (request == "any") {
    p.reason = "--cpu any";
  } else if (request != "auto") {
    if (!isCpuRequest(request))
      throw std::invalid_argument("--cpu needs auto, any or a CPU number, not '" + request + "'");
    // Digits only: too many for an int are past CPU_SETSIZE too.
    const int cpu = request.size() > 6 ? CPU_SETSIZE : std::stoi(request);
    if (cpu >= CPU_SETSIZE || !CPU_ISSET(cpu, &allowed))
      throw std::invalid_argument("--cpu " + request + ": this process may not run on that CPU");
    chosen = cpu;
  } else if (p.cpus.size() < 2) {
    p.reason = "one CPU";
  } else {
    for (int cpu : p.cpus) {
      if (!pinCallingThreadTo(cpu)) break;
      p.probeSeconds.push_back(probeSeconds(probe));
    }
    if (p.probeSeconds.size() == p.cpus.size()) {
      chosen = p.cpus[fastestCpu(p.probeSeconds)];
    } else {
      p.reason = "cannot pin threads";
      p.probeSeconds.clear();
      pinCallingThread(allowed);
    }
  }
  if (chosen >= 0) {
    if (pinCallingThreadTo(chosen)) {
      p.solverCpu = chosen;
      allowedSet = othersSet = allowed;
      if (CPU_COUNT(&allowed) > 1) CPU_CLR(chosen, &othersSet);
      solverPlaced = true;
    } else {
      p.reason = "cannot pin threads";
      pinCallingThread(allowed);
    }
  }
  return p;
}

void placeEvaluationThread() {
  if (solverPlaced) pinCallingThread(othersSet);
}

void placeBackgroundThread() {
  if (solverPlaced) pinCallingThread(allowedSet);
}

}  // namespace pipelay
