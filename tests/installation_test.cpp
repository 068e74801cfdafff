// Installation sequences (inputs/installation/): the lay-down scene, run to its end.
#include <gtest/gtest.h>

#include <cmath>

#include "io/scene_reader.h"
#include "scene_run.h"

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
