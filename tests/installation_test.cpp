// Installation sequences (inputs/installation/): the lay-down scene, run to its end.
#include <gtest/gtest.h>

#include <cmath>

#include "io/scene_reader.h"
#include "model/build_model.h"
#include "restart/checkpoint_file.h"
#include "scene_run.h"
#include "stages/stage_runner.h"

namespace pipelay {
namespace {

TEST(Installation, LayDownLeavesThePipeStraightOnTheSeabedItsLengthFromTheAnchor) {
  SceneRun run(readScene(std::string(PIPELAY_SOURCE_DIR) + "/inputs/installation/laydown.yaml"));
  // The lowering stopped on its condition (the pipe end near the seabed), long before its 200 s.
  EXPECT_LT(run.figures.at("stage lower steps"), 1900);
  const double paidOut = run.figures.at("stage lower winch pipe.cable length") - 10;
  EXPECT_GT(paidOut, 40);  // at least the 50 m drop less the cable's incline
  EXPECT_LT(paidOut, 95);
  EXPECT_GT(run.figures.at("stage lower winch pipe.cable tension"), 0);
  // Released, the pipe lies straight on the flat seabed along the lay direction: its end is the
  // pipe's 200 m (stretched by at most 25 kN / EA = 7e-6) from the anchored first node, resting on
  // its outer radius (sunk by its weight over the penalty, micrometres).
  const Eigen::Vector3d anchor = run.position(0);
  const int end = run.model.nodeSets.at("pipe.pipe.end").front();
  const Eigen::Vector3d x = run.position(end);
  EXPECT_NEAR(x.x() - anchor.x(), 200.0, 0.01);
  EXPECT_NEAR(x.y(), 0.0, 1e-6);
  EXPECT_NEAR(x.z(), -50 + 0.5 * 0.32385, 0.005);
  // The cable is out of the model: the summary's envelope still covers every stage.
  EXPECT_GT(run.figures.at("envelope max pipe top tension"), 50);
  EXPECT_LT(run.figures.at("envelope max strain"), 0.003);  // the pipe stays elastic (0.15 %)
}

}  // namespace
}  // namespace pipelay

#include <cstring>

#include "test_files.h"

namespace pipelay {
namespace {

TEST(Installation, AbandonedPipeIsRecoveredAndTheRecoveryRestartsFromTheLeftPipe) {
  // The whole sequence in one run, then the recovery alone, restarted from the checkpoint at the
  // end of `leave` (README's two-run form): the same end, bit for bit.
  const std::string path = std::string(PIPELAY_SOURCE_DIR) + "/inputs/installation/abandonment_recovery.yaml";
  const Scene scene = readScene(path);
  const Model model = buildModel(scene);
  TempDir dir("pipelay_ar");
  auto run = [&](const std::string& out, const Checkpoint* restart) {
    Timers timers;
    auto runner = std::make_unique<StageRunner>(scene, model, timers);
    RunOptions options;
    options.quiet = true;
    options.outputDirectory = out;
    options.restart = restart;
    options.fromStage = restart ? "recover" : "";
    std::map<std::string, double> figures;
    for (const SummaryLine& line : runner->run(options)) figures[line.label] = line.value;
    return std::make_pair(runner->configuration(), figures);
  };
  const auto [whole, figures] = run(dir / "whole", nullptr);
  const int end = model.nodeSets.at("pipe.pipe.end").front();
  // Abandoned: the pipe end came down to the seabed, and stayed there while left.
  EXPECT_LT(figures.at("envelope min winch pipe.cable tension"), figures.at("envelope max winch pipe.cable tension"));
  EXPECT_GT(figures.at("stage abandon winch pipe.cable length"), 50);
  // Recovered: paid in until the end is back 20 m below the surface (the stop condition).
  EXPECT_GT(whole.position[end].z(), -20);
  EXPECT_LT(whole.position[end].z(), -19);
  EXPECT_LT(figures.at("stage recover winch pipe.cable length"),
            figures.at("stage abandon winch pipe.cable length"));

  const Checkpoint left = readCheckpoint(dir / "whole/checkpoints/05_leave_end.h5");
  const auto [recovered, again] = run(dir / "recovered", &left);
  ASSERT_EQ(recovered.position.size(), whole.position.size());
  for (size_t n = 0; n < whole.position.size(); ++n) {
    EXPECT_EQ(std::memcmp(whole.position[n].data(), recovered.position[n].data(), 3 * sizeof(double)), 0) << n;
    EXPECT_EQ(whole.rotation[n].coeffs(), recovered.rotation[n].coeffs()) << n;
  }
  EXPECT_EQ(again.at("stage recover winch pipe.cable tension"),
            figures.at("stage recover winch pipe.cable tension"));
}

TEST(Installation, EveryExampleSceneIsValid) {
  // What `pipelay --check` does for each of inputs/: read and validate (files it names included).
  int scenes = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::string(PIPELAY_SOURCE_DIR) + "/inputs"))
    if (entry.path().extension() == ".yaml") {
      EXPECT_NO_THROW(readScene(entry.path().string())) << entry.path();
      ++scenes;
    }
  EXPECT_GE(scenes, 8);
}

}  // namespace
}  // namespace pipelay
