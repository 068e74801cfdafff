// pipelay: statics (and, later, dynamics) of an offshore pipeline from the vessel to the seabed.
//
//   pipelay SCENE.yaml [-o OUTDIR] [--overwrite] [--quiet]   run a scene
//           [--cores N] [--cpu auto|any|N]                    ... on 1 or 2 threads, placed
//           [--restart CHECKPOINT [--from-stage NAME]]        ... resumed from a checkpoint
//   pipelay --check SCENE.yaml                               validate a scene without solving
//   pipelay --help                                           options and the scene format
//
// Steps: 1. read and validate the scene (every problem reported, nothing solved on bad input);
// 2. build the model and only the physics modules the scene names; 3. run the stages in order;
// 4. print the summary ("label: value unit" per line) and where the time went.
#include <sched.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>

#include "beam/corotational_element.h"
#include "io/result_writer.h"
#include "io/scene_reader.h"
#include "model/build_model.h"
#include "solver/parallel.h"
#include "stages/stage_runner.h"
#include "timing/cpu_placement.h"
#include "timing/timers.h"

namespace {

const char* kUsage =
    "usage: pipelay SCENE.yaml [-o OUTDIR] [--overwrite] [--quiet] [--cores N] [--cpu WHERE]\n"
    "               [--restart CHECKPOINT [--from-stage NAME]]\n"
    "       pipelay --check SCENE.yaml\n"
    "       pipelay --help\n"
    "\n"
    "  SCENE.yaml     the scene to run (YAML, SI units; format below)\n"
    "  -o OUTDIR      where results go (default: out/<scene name>); one folder per stage with\n"
    "                 nodes.csv, elements.csv, convergence.csv and VTK frames (.pvd) for ParaView\n"
    "  --overwrite    allow writing into an output folder that already holds files\n"
    "  --quiet        no progress lines, only the summary\n"
    "  --cores N      1 or 2: evaluate the model on this many threads (default: 2 for 100\n"
    "                 elements or more when the process runs alone, without mpirun, and may\n"
    "                 use two CPUs; else 1). The results are the same, bit for bit\n"
    "  --cpu WHERE    the CPU of the solver's thread: auto (default) times a short probe on each\n"
    "                 CPU and keeps the solver on the fastest, when it evaluates on one thread\n"
    "                 and the run has the machine to itself (not under mpirun; the CPUs of a\n"
    "                 virtual machine may differ in speed); any: wherever the system puts it;\n"
    "                 N: on CPU N\n"
    "  --restart CHECKPOINT\n"
    "                 resume from a checkpoint (OUTDIR/checkpoints/*.h5: one at the end of every\n"
    "                 stage, and inside dynamic stages with checkpoint_every/checkpoint_interval):\n"
    "                 the same scene goes on where the checkpoint was written\n"
    "  --from-stage NAME\n"
    "                 with --restart: stage NAME of this (possibly edited) scene starts from the\n"
    "                 state at the end of the checkpoint's stage\n"
    "  --check        validate the scene and exit: 0 when valid, 1 with every problem listed\n"
    "  --help         this text\n"
    "\n"
    "Run with mpirun -np N for a distributed solve (the default linear solver then is gmres).\n"
    "Exit status: 0 success, 1 invalid scene or options, 2 a stage failed to converge.\n";

struct Options {
  std::string scene, output, restart, fromStage;
  bool check = false, help = false, overwrite = false, quiet = false;
  int threads = 0;  // 0: the default (defaultThreads)
  std::string cpu = "auto";  // placeSolverThread's request
};

// Two threads when this process is the only rank, may run on two CPUs, and the model is large
// enough: the second evaluates half of the model (StaticProblem). Under mpirun the ranks already
// share the cores. On small models the hand-over and the cache lines that travel between the cores
// cost more than the second core saves: the paper's 20-element J-lay's 180 s of time stepping took
// 0.26-0.27 s on one thread and 0.28-0.36 s on two (2-core EPYC); 200 elements took 0.97-1.19 ms
// per step on two, 1.46-1.62 ms on one.
constexpr int kElementsForTwoThreads = 100;

int defaultThreads(const pipelay::Model& model) {
  if (pipelay::mpiSize() > 1 || model.elementCount() < kElementsForTwoThreads) return 1;
  cpu_set_t cpus;
  if (sched_getaffinity(0, sizeof cpus, &cpus) != 0) return 1;
  return CPU_COUNT(&cpus) >= 2 ? 2 : 1;
}

// The CPU placement's probe (timing/cpu_placement.h): the beam's kernel on eight bent elements
// with their tangents, the largest piece of a time step's arithmetic (1.2-1.6 us a call on the
// sandbox), ten times.
void placementProbe() {
  static const std::array<pipelay::ElementNodes, pipelay::kElementLanes> nodes = [] {
    std::array<pipelay::ElementNodes, pipelay::kElementLanes> n;
    for (int i = 0; i < pipelay::kElementLanes; ++i) {
      const double bend = 0.01 * (i + 1);
      n[i] = {Eigen::Vector3d::Zero(), Eigen::Vector3d(5.0, 0.1 * bend, -bend),
              Eigen::Quaterniond(Eigen::AngleAxisd(bend, Eigen::Vector3d::UnitY())),
              Eigen::Quaterniond(Eigen::AngleAxisd(-bend, Eigen::Vector3d(0, 0.6, 0.8)))};
    }
    return n;
  }();
  const double restLength[pipelay::kElementLanes] = {5, 5, 5, 5, 5, 5, 5, 5};
  pipelay::BeamStiffness stiffness[pipelay::kElementLanes];
  for (pipelay::BeamStiffness& k : stiffness) k = {3.5e9, 9.0e6, 7.0e6};
  pipelay::CorotationalResponse response[pipelay::kElementLanes];
  for (int call = 0; call < 10; ++call)
    pipelay::evaluateCorotationalElements(pipelay::kElementLanes, nodes.data(), restLength,
                                          stiffness, true, response);
}

// The solver's thread placed as `request` asks (timing/cpu_placement.h). "auto" pins only a run on
// one evaluation thread: with two, pinned threads waited longer for each other than the free ones
// (200-element J-lay: 6 %).
pipelay::CpuPlacement placeSolver(const std::string& request, int threads) {
  std::string notHere;
  if (request == "auto")
    notHere = threads > 1 ? "two evaluation threads" : pipelay::reasonNotToPlace(pipelay::mpiSize() > 1);
  if (notHere.empty()) return pipelay::placeSolverThread(request, placementProbe);
  pipelay::CpuPlacement none;
  none.reason = notHere;
  return none;
}

// "cpu: solver on CPU 0 (probe CPU 0: 10.1 us; CPU 1: 13.2 us)", or why nothing was pinned.
std::string describe(const pipelay::CpuPlacement& p) {
  if (p.solverCpu < 0) return "cpu: not pinned (" + p.reason + ")";
  std::string text = "cpu: solver on CPU " + std::to_string(p.solverCpu);
  for (std::size_t i = 0; i < p.probeSeconds.size(); ++i) {
    char probe[64];
    std::snprintf(probe, sizeof probe, "%sCPU %d: %.1f us", i == 0 ? " (probe " : "; ", p.cpus[i],
                  1e6 * p.probeSeconds[i]);
    text += probe;
  }
  return text + (p.probeSeconds.empty() ? "" : ")");
}

bool parse(int argc, char** argv, Options& o, std::string& error) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") o.help = true;
    else if (a == "--check") o.check = true;
    else if (a == "--overwrite") o.overwrite = true;
    else if (a == "--quiet") o.quiet = true;
    else if (a == "--cores") {  // not --threads: Kokkos reads that one
      if (++i == argc) return error = "--cores needs 1 or 2", false;
      const std::string n = argv[i];
      if (n != "1" && n != "2") return error = "--cores needs 1 or 2, not '" + n + "'", false;
      o.threads = std::stoi(n);
    } else if (a == "--cpu") {
      if (++i == argc) return error = "--cpu needs auto, any or a CPU number", false;
      o.cpu = argv[i];
      if (!pipelay::isCpuRequest(o.cpu))
        return error = "--cpu needs auto, any or a CPU number, not '" + o.cpu + "'", false;
    } else if (a == "-o") {
      if (++i == argc) return error = "-o needs a folder", false;
      o.output = argv[i];
    } else if (a == "--restart") {
      if (++i == argc) return error = "--restart needs a checkpoint file", false;
      o.restart = argv[i];
    } else if (a == "--from-stage") {
      if (++i == argc) return error = "--from-stage needs a stage name", false;
      o.fromStage = argv[i];
    } else if (!a.empty() && a[0] == '-') return error = "unknown option '" + a + "'", false;
    else if (o.scene.empty()) o.scene = a;
    else return error = "more than one scene given ('" + o.scene + "', '" + a + "')", false;
  }
  if (!o.help && o.scene.empty()) return error = "no scene given", false;
  if (!o.fromStage.empty() && o.restart.empty())
    return error = "--from-stage needs --restart CHECKPOINT", false;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const auto start = std::chrono::steady_clock::now();
  pipelay::ParallelSession session(&argc, &argv);
  const bool root = pipelay::mpiRank() == 0;

  Options options;
  std::string error;
  if (!parse(argc, argv, options, error)) {
    if (root) std::fprintf(stderr, "pipelay: %s\n%s", error.c_str(), kUsage);
    return 1;
  }
  if (options.help) {
    if (root) std::printf("%s\n%s", kUsage, pipelay::sceneReference().c_str());
    return 0;
  }

  pipelay::Scene scene;
  try {
    scene = pipelay::readScene(options.scene);
  } catch (const pipelay::SceneError& e) {
    if (root) std::fprintf(stderr, "%s\n%s: %zu problem(s); nothing was solved\n", e.what(),
                           options.scene.c_str(), e.problems().size());
    return 1;
  }
  if (options.check) {
    if (root) std::printf("%s: valid\n", options.scene.c_str());
    return 0;
  }

  pipelay::Timers timers;
  try {
    const pipelay::Model model = pipelay::buildModel(scene);
    pipelay::RunOptions run;
    run.quiet = options.quiet;
    run.outputDirectory = options.output.empty()
                              ? "out/" + std::filesystem::path(options.scene).stem().string()
                              : options.output;
    // Every rank must learn whether the root could use the output folder.
    std::string folderProblem;
    if (root) {
      try {
        pipelay::prepareOutputDirectory(run.outputDirectory, options.overwrite);
      } catch (const std::exception& e) {
        folderProblem = e.what();
      }
    }
    if (pipelay::globalMax(folderProblem.empty() ? 0.0 : 1.0) > 0) {
      if (root) std::fprintf(stderr, "pipelay: %s\n", folderProblem.c_str());
      return 1;
    }

    pipelay::Checkpoint checkpoint;
    if (!options.restart.empty()) {
      // Every rank reads it (all restore it) and learns whether all could.
      std::string problem;
      try {
        checkpoint = pipelay::readCheckpoint(options.restart);
      } catch (const pipelay::CheckpointError& e) {
        problem = e.what();
      }
      if (pipelay::globalMax(problem.empty() ? 0.0 : 1.0) > 0)
        throw pipelay::CheckpointError(problem.empty() ? "cannot read checkpoint '" + options.restart +
                                                             "' on another rank"
                                                       : problem);
      run.restart = &checkpoint;
      run.fromStage = options.fromStage;
    }
    const int threads = options.threads > 0 ? options.threads : defaultThreads(model);
    // Before any helper thread starts (StageRunner's), which would inherit the solver's pin.
    const auto placing = std::chrono::steady_clock::now();
    const pipelay::CpuPlacement cpus = placeSolver(options.cpu, threads);
    timers.add("cpu placement",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - placing).count());
    if (root && !options.quiet) std::printf("%s\n", describe(cpus).c_str());
    pipelay::StageRunner runner(scene, model, timers, threads);
    const auto lines = runner.run(run);
    if (root) {
      std::printf("nodes: %d\nelements: %d\n", model.nodeCount(), model.elementCount());
      for (const auto& l : lines)
        std::printf("%s: %.10g%s%s\n", l.label.c_str(), l.value, l.unit.empty() ? "" : " ",
                    l.unit.c_str());
      std::printf("results: %s\n", run.outputDirectory.c_str());
    }
  } catch (const pipelay::CheckpointError& e) {
    // Every rank read the same file and scene: the same decision everywhere.
    const std::string what = e.what();
    const std::string where = what.find(options.restart) == std::string::npos ? options.restart + ": " : "";
    if (root) std::fprintf(stderr, "pipelay: %s%s\n", where.c_str(), what.c_str());
    return 1;
  } catch (const pipelay::StageFailure& e) {
    // Stage failures are collective decisions: every rank gets here together.
    if (root) std::fprintf(stderr, "pipelay: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    // Possibly met by this rank alone (a file the root could not write, ...): say it here, then
    // take the other ranks down rather than leave them waiting.
    std::fprintf(stderr, "pipelay (rank %d): %s\n", pipelay::mpiRank(), e.what());
    if (pipelay::mpiSize() > 1) pipelay::abortAllRanks(1);
    return 1;
  }
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (root) std::printf("%stime total: %.6f s\n", timers.report(total).c_str(), total);
  return 0;
}
