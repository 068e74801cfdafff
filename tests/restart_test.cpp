// Checkpoint and restart through the stage runner: a run resumed from a checkpoint must end in the
// very state, bit for bit, of the run that was not interrupted. Compared: every array and counter of
// the checkpoints both runs write at the end of their last stage (positions, quaternions, rates,
// the seabed's anchors, the sea, loads, summary).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/scene_reader.h"
#include "model/build_model.h"
#include "restart/checkpoint_file.h"
#include "stages/stage_runner.h"
#include "test_files.h"

namespace pipelay {
namespace {

namespace fs = std::filesystem;

// Runs a scene into `out` (results and checkpoints), optionally from a checkpoint. `keep`: a folder
// where every checkpoint is copied as soon as it exists (the runner keeps only the last two). A
// checkpoint being written is a hidden temporary file until it is complete: not copied.
void run(const std::string& text, const std::string& out, const Checkpoint* restart = nullptr,
         const std::string& fromStage = "", const std::string& keep = "") {
  const Scene scene = parseScene(text, "restart.yaml");
  const Model model = buildModel(scene);
  Timers timers;
  StageRunner runner(scene, model, timers);
  RunOptions options;
  options.quiet = true;
  options.outputDirectory = out;
  options.restart = restart;
  options.fromStage = fromStage;
  if (!keep.empty())
    options.onStep = [&](const Configuration&) {
      if (!fs::exists(out + "/checkpoints")) return;
      for (const auto& entry : fs::directory_iterator(out + "/checkpoints"))
        if (entry.path().filename().string()[0] != '.' &&
            !fs::exists(fs::path(keep) / entry.path().filename()))
          fs::copy_file(entry.path(), fs::path(keep) / entry.path().filename());
    };
  runner.run(options);
}

// Every array, integer and string of two checkpoints, bit for bit (the rank count aside).
void expectSameState(const std::string& a, const std::string& b) {
  const Checkpoint x = readCheckpoint(a), y = readCheckpoint(b);
  EXPECT_EQ(x.stageIndex, y.stageIndex);
  EXPECT_EQ(std::memcmp(&x.time, &y.time, sizeof(double)), 0) << x.time << " vs " << y.time;
  ASSERT_EQ(x.arrays.size(), y.arrays.size());
  for (const auto& [name, values] : x.arrays) {
    ASSERT_EQ(y.arrays.count(name), 1u) << name;
    const std::vector<double>& other = y.arrays.at(name);
    ASSERT_EQ(values.size(), other.size()) << name;
    EXPECT_TRUE(values.empty() ||
                std::memcmp(values.data(), other.data(), values.size() * sizeof(double)) == 0)
        << name << " differs";
  }
  EXPECT_EQ(x.integers, y.integers);
  EXPECT_EQ(x.strings, y.strings);
}

// The paper's dynamic J-lay, 12 s of lay (120 steps) with a checkpoint every 30 steps.
std::string jlay() {
  std::string text = fileText(std::string(PIPELAY_SOURCE_DIR) + "/inputs/paper/jlay_dynamic_8_5.yaml");
  return replaced(text, "duration: 180", "duration: 12\n    checkpoint_every: 30");
}

TEST(Restart, JLayResumedInsideTheLayEndsBitForBitLikeTheUninterruptedRun) {
  TempDir dir("pipelay_restart_jlay");
  const std::string text = jlay();
  run(text, dir / "full");
  // The runner kept the last two in-stage checkpoints: steps 60 and 90.
  const std::string at60 = dir / "full/checkpoints/04_lay_step0000060.h5";
  const std::string at90 = dir / "full/checkpoints/04_lay_step0000090.h5";
  EXPECT_FALSE(fs::exists(dir / "full/checkpoints/04_lay_step0000030.h5"));
  ASSERT_TRUE(fs::exists(at60));
  ASSERT_TRUE(fs::exists(at90));

  // At step 60 the touchdown zone is sliding sideways: friction anchors have moved off the
  // straight line the pipe was laid on (stick-slip history that the restart must carry).
  const Checkpoint mid = readCheckpoint(at60);
  EXPECT_FALSE(mid.stageFinished);
  EXPECT_NEAR(mid.time, 6.0, 1e-9);
  double slid = 0;
  const std::vector<double>& anchor = mid.arrays.at("module/seabed/anchor");
  for (size_t n = 0; n < anchor.size() / 3; ++n) slid = std::max(slid, std::abs(anchor[3 * n + 1]));
  EXPECT_GT(slid, 1e-4);

  run(text, dir / "from60", &mid);
  expectSameState(dir / "full/checkpoints/04_lay_end.h5", dir / "from60/checkpoints/04_lay_end.h5");
  // A restarted run checkpoints too; restarting from its checkpoint still gives the same end.
  const Checkpoint again = readCheckpoint(dir / "from60/checkpoints/04_lay_step0000090.h5");
  run(text, dir / "from90", &again);
  expectSameState(dir / "full/checkpoints/04_lay_end.h5", dir / "from90/checkpoints/04_lay_end.h5");
}

TEST(Restart, FromAStageBoundaryTheNextStagesRunAsInTheUninterruptedRun) {
  TempDir dir("pipelay_restart_boundary");
  const std::string text = jlay();
  run(text, dir / "full");
  const Checkpoint boundary = readCheckpoint(dir / "full/checkpoints/03_to_vessel_end.h5");
  EXPECT_TRUE(boundary.stageFinished);
  run(text, dir / "resumed", &boundary);
  EXPECT_FALSE(fs::exists(dir / "resumed/01_settle"));  // only the stages after it ran
  expectSameState(dir / "full/checkpoints/04_lay_end.h5", dir / "resumed/checkpoints/04_lay_end.h5");
}

// A 10 m pipe pinned at one end swinging down under gravity, with too few Newton iterations
// allowed for its first steps: the time step is cut back (from 0.25 s down to 1/128 s) and grown
// again, with a checkpoint after every step.
const char* kSwing = R"(
sections:
  - {name: s, outer_diameter: 0.32385, wall_thickness: 0.0175, youngs_modulus: 207.0e9,
     poisson_ratio: 0.3, density: 7850}
lines:
  - {name: pipe, section: s, start: [0, 0, 0], end: [10, 0, 0], elements: 10}
modules: {beam: {}, gravity: {}}
solver: {max_iterations: 4}
stages:
  - name: hold
    boundary_conditions:
      - {node: pipe.start, fix: [x, y, z, rx]}
      - {node: pipe.end, fix: [x, y, z]}
  - name: swing
    type: dynamic
    duration: 2
    time_step: 0.25
    checkpoint_every: 1
    boundary_conditions:
      - {node: pipe.start, fix: [x, y, z, rx]}
)";

// Checkpoints are written in the background: one that cannot be written still stops the run,
// with what went wrong, at the next checkpoint (here after the first step of the swing).
TEST(Restart, ACheckpointThatCannotBeWrittenStopsTheRun) {
  TempDir dir("pipelay_restart_unwritable");
  { std::ofstream(dir / "blocker") << "a file where the checkpoint folder should go\n"; }
  const Scene scene = parseScene(kSwing, "swing.yaml");
  const Model model = buildModel(scene);
  Timers timers;
  StageRunner runner(scene, model, timers);
  RunOptions options;
  options.quiet = true;
  options.checkpointDirectory = (fs::path(dir / "blocker") / "checkpoints").string();
  std::vector<double> stepTimes;
  options.onStep = [&](const Configuration& c) { stepTimes.push_back(c.time); };
  try {
    runner.run(options);
    ADD_FAILURE() << "the run went on without its checkpoints";
  } catch (const StageFailure& e) {
    EXPECT_NE(std::string(e.what()).find("blocker"), std::string::npos) << e.what();
  }
  EXPECT_LE(stepTimes.size(), 2u);  // the hold, and at most the swing's first step
}

TEST(Restart, RightAfterATimeStepCutBackTheRunResumesExactly) {
  TempDir dir("pipelay_restart_cutback");
  fs::create_directories(dir / "kept");
  run(kSwing, dir / "full", nullptr, "", dir / "kept");
  // The first checkpoint off the 0.25 s grid follows a cut-back.
  std::string afterCut;
  for (int step = 1; step < 400 && afterCut.empty(); ++step) {
    char name[64];
    std::snprintf(name, sizeof name, "02_swing_step%07d.h5", step);
    const std::string path = dir / ("kept/" + std::string(name));
    if (!fs::exists(path)) continue;
    const double t = readCheckpoint(path).time;
    if (std::abs(t / 0.25 - std::round(t / 0.25)) > 1e-9) afterCut = path;
  }
  ASSERT_FALSE(afterCut.empty()) << "the scene no longer cuts its time step back";
  const Checkpoint cut = readCheckpoint(afterCut);
  EXPECT_LT(cut.arrays.at("dynamic/dt")[0], 0.25);  // still on the reduced step
  run(kSwing, dir / "resumed", &cut);
  expectSameState(dir / "full/checkpoints/02_swing_end.h5", dir / "resumed/checkpoints/02_swing_end.h5");
}

TEST(Restart, DamagedCheckpointIsRefusedAndThePreviousOneStillResumes) {
  TempDir dir("pipelay_restart_damaged");
  const std::string text = jlay();
  run(text, dir / "full");
  const std::string newest = dir / "full/checkpoints/04_lay_step0000090.h5";
  const std::string damaged = dir / "damaged.h5";
  fs::copy_file(newest, damaged);
  fs::resize_file(damaged, fs::file_size(damaged) / 2);
  try {
    readCheckpoint(damaged);
    ADD_FAILURE() << "a truncated checkpoint was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find(damaged), std::string::npos) << e.what();
  }
  const Checkpoint previous = readCheckpoint(dir / "full/checkpoints/04_lay_step0000060.h5");
  run(text, dir / "resumed", &previous);
  expectSameState(dir / "full/checkpoints/04_lay_end.h5", dir / "resumed/checkpoints/04_lay_end.h5");
}

// The message of the CheckpointError that resuming `text` from `checkpoint` throws.
std::string refusal(const std::string& text, const Checkpoint& checkpoint, const std::string& from,
                    const std::string& out) {
  try {
    run(text, out, &checkpoint, from);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Restart, CheckpointOfAnotherSceneOrModelIsRefusedWithWhatDiffers) {
  TempDir dir("pipelay_restart_refused");
  const std::string text = jlay();
  run(text, dir / "full");
  const Checkpoint mid = readCheckpoint(dir / "full/checkpoints/04_lay_step0000060.h5");
  const Checkpoint end = readCheckpoint(dir / "full/checkpoints/03_to_vessel_end.h5");
  const std::string edited = replaced(text, "output_every: 10", "output_every: 5");

  // Recovering needs the very scene, and the very sea (as another libm might regenerate it).
  EXPECT_NE(refusal(edited, mid, "", dir / "a").find("written for another scene"), std::string::npos);
  Checkpoint otherSea = mid;
  otherSea.arrays.at("sea/components")[5] *= 1 + 1e-15;
  EXPECT_NE(refusal(text, otherSea, "", dir / "g").find("the scene's sea differs"), std::string::npos);
  // A stage of an edited scene starts from a stage's end, not from inside one...
  EXPECT_NE(refusal(edited, mid, "lay", dir / "b").find("inside stage 'lay'"), std::string::npos);
  EXPECT_NE(refusal(edited, end, "relay", dir / "c").find("no stage named 'relay'"), std::string::npos);
  // ... and on the same model.
  const std::string finer = replaced(text, "elements: 20", "elements: 40");
  const std::string message = refusal(finer, end, "lay", dir / "d");
  EXPECT_NE(message.find("21 nodes, 20 elements"), std::string::npos) << message;
  EXPECT_NE(message.find("41 nodes, 40 elements"), std::string::npos) << message;
  // The edited scene itself is accepted from the stage boundary, also with another sea.
  EXPECT_EQ(refusal(edited, end, "lay", dir / "e"), "(accepted)");
  EXPECT_EQ(refusal(replaced(text, "hs: 3.0", "hs: 2.0"), end, "lay", dir / "f"), "(accepted)");
}

}  // namespace
}  // namespace pipelay
