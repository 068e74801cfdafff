// Runs a scene's stages in order, each from the state the previous one left. A static stage walks
// its load factors 0 -> 1; a step Newton cannot solve is cut in half (state restored) and grown again
// after it succeeds, down to a floor, where the run stops with the reason.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "assembly/dof_map.h"
#include "io/result_writer.h"
#include "io/scene.h"
#include "model/configuration.h"
#include "module.h"
#include "solver/nox_solver.h"
#include "stages/static_problem.h"
#include "timing/timers.h"

namespace pipelay {

class StageFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  std::string outputDirectory;  // empty: write nothing
  bool quiet = false;           // no progress lines
  // Called after every accepted step with the new state (time histories, studies, tests).
  std::function<void(const Configuration&)> onStep;
};

class StageRunner {
 public:
  // Builds the modules the scene names (and only those), the DOF map and the solver.
  StageRunner(const Scene& scene, const Model& model, Timers& timers);
  ~StageRunner();
  // Throws StageFailure when a stage cannot be completed.
  std::vector<SummaryLine> run(const RunOptions& options);
  const Configuration& configuration() const { return configuration_; }
  // Reactions at the end of the last stage, per node.
  const std::vector<Vector6d>& reactions() const { return reactions_; }
  // Every module's result columns at the current state.
  ElementResults elementResults() const { return problem_.elementResults(configuration_); }
  // Newton iterations of every converged step, in order (for convergence studies).
  const std::vector<SolveReport>& solveReports() const { return reports_; }

 private:
  using LoadKey = std::pair<int, bool>;  // node, follower
  struct Goal;
  struct StageSetup;
  StageSetup beginStage(const StageSpec& stage, int index, const RunOptions& options);
  void runStatic(const StageSpec& stage, int index, const RunOptions& options);
  void runDynamic(const StageSpec& stage, int index, const RunOptions& options);
  // One row of a dynamic stage's history.csv at the current state, whose F (owned rows) is
  // `force`. Collective (reactions).
  void recordHistory(const StageSpec& stage, const std::vector<double>& force, StageWriter* writer);
  // The nodal loads a stage ramps to (summed per node and kind).
  std::map<LoadKey, Vector6d> stageLoads(const StageSpec& stage) const;
  // Accepts a converged increment unless a module rejects the state it leads to; returns that
  // state through `next`.
  bool accept(const std::vector<double>& increment, SolveReport& report, Configuration& next);
  void finishStage(const StageSpec& stage, std::map<LoadKey, Vector6d> target, int steps,
                   int iterations, StageWriter* writer);
  std::vector<Goal> goals(const StageSpec& stage) const;
  // The stage's prescribed DOF at load factor lambda (time: for a vessel-following node).
  std::vector<NodalConstraint> constraintsAt(const std::vector<Goal>& goals, double lambda,
                                             double time, bool dynamic) const;
  std::vector<NodalLoad> loadsAt(const std::map<LoadKey, Vector6d>& from,
                                 const std::map<LoadKey, Vector6d>& to, double lambda) const;
  std::vector<int> nodes(const NodeRef& ref) const;
  std::vector<SummaryLine> summary() const;

  const Scene& scene_;
  const Model& model_;
  Environment environment_;  // the scene's, with the sea state of a `waves` module
  std::vector<std::unique_ptr<PhysicsModule>> modules_;
  const class Vessel* vessel_ = nullptr;  // the `vessel` module, when the scene has one
  Timers& timers_;
  DofMap map_;
  StaticProblem problem_;
  std::unique_ptr<NewtonSolver> solver_;
  Configuration configuration_;
  Configuration stageStart_;
  std::map<LoadKey, Vector6d> loads_;  // nodal loads acting at the end of the last stage
  std::vector<Vector6d> reactions_;
  std::vector<SolveReport> reports_;
  std::vector<SummaryLine> stageLines_;
};

}  // namespace pipelay
