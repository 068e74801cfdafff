// Result files of one stage, in OUTDIR/<NN>_<stage>/:
//   nodes.csv        final state per node: arc length, position, displacement, rotation vector, reactions
//   elements.csv     final per-element results: every column the modules report (section forces, strain)
//   convergence.csv  one row per Newton iteration of every load step (the paper's convergence plots)
//   history.csv      dynamic stages: per time step, the modules' figures and chosen nodes' motion
//   frames/step_NNNN.vtu + <stage>.pvd   every converged step, for ParaView
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "io/background_writer.h"
#include "model/configuration.h"
#include "model/model.h"
#include "module.h"
#include "scene.h"
#include "solver/nonlinear_problem.h"

namespace pipelay {

// One load (sub-)step's solve, as the convergence file records it.
struct StepRecord {
  int step = 0;           // 1-based counter of attempted steps in the stage
  double loadFactor = 0;  // stage load factor the step aimed at
  bool converged = false;
  SolveReport report;
};

// Refuses (std::runtime_error naming the folder) to use a folder that already holds files unless
// overwrite is true; creates it (and parents) otherwise.
void prepareOutputDirectory(const std::string& directory, bool overwrite);

// OUTDIR/summary.csv: label,value,unit of every line of the run's summary.
void writeSummary(const std::string& outputDirectory, const std::vector<SummaryLine>& lines);

class StageWriter {
 public:
  // stageIndex is 0-based; the stage folder is OUTDIR/<stageIndex+1, 2 digits>_<stageName>.
  StageWriter(const std::string& outputDirectory, int stageIndex, const std::string& stageName,
              const OutputSpec& spec);
  // A converged step: VTK frame (when enabled), written in the background (finish() waits for it;
  // a failure to write it is thrown by a later writeFrame or by finish). reactions: 6 per node
  // (force, moment), zero where free.
  void writeFrame(double loadFactor, const Model& model, const Configuration& configuration,
                  const ElementResults& elementResults, const std::vector<Vector6d>& reactions);
  void recordStep(const StepRecord& record);
  // history.csv: a row per time step, time_s and then the columns. setHistoryColumns names the
  // columns of the rows recorded after it: before a stage's first row, and again whenever they
  // change (a line's seabed figures appear when it first touches down). The file has every column
  // any row had, in the order they first came; a row leaves the ones it did not have empty.
  bool hasHistoryColumns() const { return historyStarted_; }
  void setHistoryColumns(const std::vector<std::string>& names);
  void recordHistory(double time, const std::vector<double>& values);  // one per current column
  // Writes nodes.csv, elements.csv (from the last frame), convergence.csv and the .pvd.
  void finish();
  // The frames written in the background so far, and the time that took (on that thread), s.
  long long backgroundFrames() const { return background_.jobsRun(); }
  double backgroundSeconds() const { return background_.jobSeconds(); }
  std::string directory() const { return directory_; }

 private:
  std::string directory_;
  std::string stageName_;
  OutputSpec spec_;
  // The convergence log's and the history's rows are formatted on the background thread, a batch
  // of kBatch steps at a time (formatting a number costs ~1k instructions: a 20-element J-lay
  // step's history row alone is 1.5 % of its time step, its log rows cost as much at the end).
  static constexpr size_t kBatch = 64;
  void formatPendingSteps();
  void formatPendingHistory();
  std::vector<std::pair<double, std::string>> frames_;  // load factor, vtu file name
  std::vector<StepRecord> pendingSteps_;  // recorded, not yet handed to the background thread
  std::string convergenceRows_;           // convergence.csv's rows so far (the background's)
  bool historyStarted_ = false;
  std::vector<std::string> historyNames_;  // every column so far, in the order they came
  std::vector<int> historyValueOf_;        // per column: its index in recordHistory's values, or -1
  size_t historyValues_ = 0;               // values per row
  // History rows not yet formatted: time, the values as recorded and historyValueOf_ then.
  struct HistoryRow {
    double time;
    std::vector<double> values;
    std::vector<int> valueOf;
  };
  std::vector<HistoryRow> pendingHistory_;
  // history.csv's rows so far (the background's), in runs of consecutive rows with the same
  // number of columns (the first n of historyNames_, those there were when they were recorded),
  // each row ending in a newline; finish() adds the columns a run lacks, empty.
  struct HistoryRun {
    size_t columns;
    std::string rows;
  };
  std::vector<HistoryRun> historyRuns_;
  // Last frame, for the CSV files.
  const Model* model_ = nullptr;
  struct Frame {
    Configuration configuration;
    ElementResults elements;
    std::vector<Vector6d> reactions;
    // Cleared while the frame's job writes it, set (release) when it is done: the frame may then
    // take another state.
    std::atomic<bool> written{true};
  };
  std::shared_ptr<Frame> last_;  // shared with its frame's job
  // Frames for reuse: one whose job is done takes the next state into the storage its vectors
  // and strings already have (a frame of the 20-element J-lay had made some 25 allocations); a
  // new one only while every other is still being written.
  std::vector<std::shared_ptr<Frame>> framePool_;
  BackgroundWriter background_;  // last: its jobs finish before the members above go
};

}  // namespace pipelay
