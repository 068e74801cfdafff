// Which CPU the solver's thread runs on. The CPUs a process may use are not always equally fast:
// on the 2-core EPYC sandbox one vCPU at times runs pipelay's element kernels 25-35 % slower than
// the other (its host core is presumably shared with another machine's work; which of the two is
// the slow one changes from one quarter of an hour to the next), and Linux starts a run on either:
// the J-lay's 1800 s of lay took 0.90 s or 1.23 s from one start to the next. So a run that
// evaluates on one thread and has the machine to itself times a probe of its own work on each CPU
// it may use (about a millisecond in all, most of it the first call of that work) and keeps its
// solver thread on the fastest. Alternated with unpinned runs (12 each): median 1.01 s against
// 1.12 s while one vCPU stayed slower for minutes; the same while both were equally fast; no
// better than chance while their speeds changed from one second to the next. The probe must be
// real work: small loops of multiply-adds, loads or branches ran equally fast on both vCPUs while
// the element kernels (large code) ran a quarter slower on one.
//
// Nothing is pinned under mpirun (the launcher binds the ranks), with a single CPU, while another
// process is running (two pinned runs could end up on one CPU; the scheduler spreads unpinned
// ones) or when the user says `--cpu any`; `--cpu N` pins the solver to CPU N without probing.
// The program's entry (src/app/main.cpp) decides; it also leaves runs on two evaluation threads
// unpinned (pinned, the two waited longer for each other: 200-element J-lay, 6 %).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace pipelay {

struct CpuPlacement {
  int solverCpu = -1;                // -1: nothing pinned
  std::string reason;                // why not, when nothing was pinned
  std::vector<int> cpus;             // the CPUs probed, in order
  std::vector<double> probeSeconds;  // and each one's best probe time
};

// Whether request is one placeSolverThread takes: "auto", "any" or a CPU number (digits).
bool isCpuRequest(const std::string& request);

// Why "auto" should not pin in this process (under mpirun; another process running), or "".
std::string reasonNotToPlace(bool underMpi);

// Places the calling thread (the solver's; call it before any helper thread exists) as above,
// timing `probe` (a few microseconds of the solver's kind of work) on each CPU. request: "auto",
// "any" or a CPU number. Throws std::invalid_argument for another request or a CPU this process
// may not use.
CpuPlacement placeSolverThread(const std::string& request, const std::function<void()>& probe);

// For the threads started after placeSolverThread pinned the solver's, whose pin they inherit
// (without a pin these do nothing): the second evaluation thread (`--cpu N --cores 2`) onto the
// other CPUs, and the output and checkpoint writers back onto every CPU the process may use (they
// work in short bursts, which the scheduler puts on an idle CPU).
void placeEvaluationThread();
void placeBackgroundThread();

// The CPU the probes found fastest: the index of the smallest time (the first of equal ones).
int fastestCpu(const std::vector<double>& probeSeconds);

}  // namespace pipelay
