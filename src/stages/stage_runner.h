// Runs a scene's stages in order, each from the state the previous one left. A static stage walks
// its load factors 0 -> 1; a step Newton cannot solve is cut in half (state restored) and grown again
// after it succeeds, down to a floor, where the run stops with the reason.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "assembly/dof_map.h"
#include "io/background_writer.h"
#include "io/result_writer.h"
#include "io/scene.h"
#include "model/configuration.h"
#include "module.h"
#include "restart/checkpoint_file.h"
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
  // Where checkpoints go: one at the end of every stage, and within dynamic stages as they ask
  // (checkpoint_every, checkpoint_interval). Empty: outputDirectory/checkpoints, or none when
  // nothing is written.
  std::string checkpointDirectory;
  // Resume from a checkpoint (StageRunner::restore explains how).
  const Checkpoint* restart = nullptr;
  std::string fromStage;
};

class StageRunner {
 public:
  // Builds the modules the scene names (and only those), the DOF map and the solver, on a copy
  // of the model (its topology never changes).
  // threads: 2 evaluates the model on two threads (StaticProblem explains how), 1 on this one.
  StageRunner(const Scene& scene, const Model& model, Timers& timers, int threads = 1);
  ~StageRunner();
  // Throws StageFailure when a stage cannot be completed, CheckpointError when options.restart
  // does not fit this scene (the message says what differs).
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
  // Where a dynamic stage is: what a checkpoint inside it must hold besides the state.
  struct DynamicProgress {
    double t0 = 0, t = 0, dt = 0;  // the stage's start time, time into it, next step size
    int steps = 0, iterations = 0, cutBacks = 0, attempt = 0;
    std::vector<double> previousForce;  // F(x_n, v_n) of HHT, 6 per global node
    Configuration stageStart;           // what the stage's supports hold
    double winchLength = 0;             // the stage's winch: its segment's unstretched length
  };
  struct Extremes {
    double min = 0, max = 0;
    std::string unit;
  };

  // The whole state in a checkpoint (collective: the HHT force is gathered), and back. `progress`:
  // inside a dynamic stage; null at the end of stage `stage`.
  Checkpoint makeCheckpoint(int stage, const DynamicProgress* progress) const;
  // Restores a checkpoint and returns the stage to run next. Without fromStage (recover) the scene
  // must be the one the checkpoint was written for (same hash) and the run continues where it
  // stopped, in the middle of a dynamic stage too. With fromStage, stage `fromStage` of this scene
  // (which may differ: later stages edited, modules added) starts from the checkpoint's state,
  // which must be the end of a stage; the model (lines, elements) must be the same.
  int restore(const Checkpoint& checkpoint, const std::string& fromStage);
  // A recovery must see the sea the checkpointed run saw (the vessel's response is built from it;
  // another libm would show here); a stage of an edited scene may bring another sea.
  void checkSameSea(const Checkpoint& checkpoint) const;
  // Writes a checkpoint (root writes, every rank takes part) to `directory`/`name`: the state is
  // copied here and written (HDF5, fsync, rename: some 5 ms) on a thread of its own while the run
  // goes on. Each call first settles the previous checkpoint.
  void writeCheckpointFile(const std::string& directory, const std::string& name, int stage,
                           const DynamicProgress* progress);
  // Waits for the checkpoint being written (collective): a run whose checkpoint could not be
  // written stops (StageFailure), at the next checkpoint or at the end of the run.
  void settleCheckpoints();
  StageSetup beginStage(const StageSpec& stage, int index, const RunOptions& options);
  void runStatic(const StageSpec& stage, int index, const RunOptions& options);
  void runDynamic(const StageSpec& stage, int index, const RunOptions& options);
  // The modules' and the winch's figures at an accepted state, which also join the envelope.
  // Valid until the next call.
  const SummaryLines& acceptedFigures(const StageSpec& stage, const std::vector<Vector6d>& reactions,
                                      const ElementResults& results);
  // One row of a dynamic stage's history.csv at the current state.
  void recordHistory(const StageSpec& stage, const std::vector<Vector6d>& reactions,
                     const ElementResults& results, StageWriter* writer);
  // The nodal loads a stage ramps to (summed per node and kind).
  std::map<LoadKey, Vector6d> stageLoads(const StageSpec& stage) const;
  // Accepts a converged increment unless a module rejects the state it leads to; returns that
  // state through `next`.
  bool accept(const std::vector<double>& increment, SolveReport& report, Configuration& next);
  // lambda: how far the stage got (1, or less when stop_when ended it).
  void finishStage(const StageSpec& stage, const std::map<LoadKey, Vector6d>& target, double lambda,
                   int steps, int iterations, StageWriter* writer);
  // Segments: index by name, unstretched length, and a winch's change of it (every element alike).
  int segmentIndex(const std::string& name) const;
  double segmentLength(int segment) const;
  void setSegmentLength(int segment, double length);
  // Takes the stage's `release` segments out: their elements stop acting, nodes left without
  // any element are held where they are, at rest.
  void releaseSegments(const StageSpec& stage);
  // Marks the nodes no active element touches (and, with atRest, stops them).
  void findOrphans(bool atRest);
  // The winch's tension and its segment's unstretched length. The tension: the support's pull
  // along the cable where the winch holds it (the segment's end node, prescribed: on the vessel),
  // else the wall tension of the segment's last element.
  void addWinchFigures(const StageSpec& stage, const std::vector<Vector6d>& reactions,
                       SummaryLines& lines) const;
  bool stopConditionMet(const StageSpec& stage) const;
  // The envelope over every accepted step of every stage: extremes of the element results and of
  // the modules' figures (top tension, touchdown, ...).
  void updateEnvelope(const SummaryLines& figures, const ElementResults& results);
  std::vector<Goal> goals(const StageSpec& stage) const;
  // The stage's prescribed DOF at load factor lambda (time: for a vessel-following node).
  std::vector<NodalConstraint> constraintsAt(const std::vector<Goal>& goals, double lambda,
                                             double time, bool dynamic) const;
  std::vector<NodalLoad> loadsAt(const std::map<LoadKey, Vector6d>& from,
                                 const std::map<LoadKey, Vector6d>& to, double lambda) const;
  const std::vector<int>& nodes(const NodeRef& ref) const;
  std::vector<SummaryLine> summary() const;

  const Scene& scene_;
  // The runner's own copy: a winch changes rest lengths, a release deactivates elements.
  Model model_;
  Environment environment_;  // the scene's; its sea (waves) only in dynamic stages
  const WaveField* sea_ = nullptr;  // the `waves` module's sea, when the scene has one
  std::vector<std::unique_ptr<PhysicsModule>> modules_;
  class Vessel* vessel_ = nullptr;  // the `vessel` module, when the scene has one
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
  std::optional<DynamicProgress> resume_;  // a dynamic stage to pick up in the middle
  std::vector<char> orphan_;               // per node: no active element touches it
  ElementResults stepResults_;  // a dynamic stage's element results, refilled at every step
  SummaryLines stepFigures_;    // acceptedFigures', refilled at every step
  std::map<std::string, Extremes> envelope_;
  // updateEnvelope's entries of the last step's columns and figures (keys: their names, in order;
  // a slot null until the entry exists). Cleared with envelope_.
  std::vector<std::string> envelopeKeys_;
  std::vector<Extremes*> envelopeSlots_;
  std::string checkpointDirectory_;        // empty: no checkpoints
  std::vector<std::string> stageCheckpoints_;  // the current stage's, oldest first
  int checkpointsWritten_ = 0;        // by the root, so far
  double checkpointLoadSeconds_ = 0;  // loading their plugin on the thread below
  // The root's checkpoint writes: one at a time, and the only HDF5 calls during a run (the
  // library is not thread-safe; a restart reads its checkpoint before any is written). Declared
  // after what its jobs write: destroyed first, it waits for them.
  BackgroundWriter checkpointWriter_;
  std::vector<std::string> historyLabels_;  // the current stage's history figures, in column order
  std::vector<int> historyNodes_;           // and its history nodes, in column order
  std::vector<double> historyValues_;       // a row's values (recordHistory's scratch)
};

}  // namespace pipelay
