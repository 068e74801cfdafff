// Whole static runs (scene -> model -> modules -> stages -> Newton) against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "io/scene_reader.h"
#include "model/build_model.h"
#include "scene_run.h"
#include "stages/stage_runner.h"

namespace pipelay {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A 10 m cantilever along x with round stiffness numbers, n elements, clamped at x = 0.
std::string cantilever(int elements, const std::string& load, int steps) {
  return R"(
sections:
  - {name: s, outer_diameter: 0.3, wall_thickness: 0.02, youngs_modulus: 2.0e11,
     poisson_ratio: 0.3, density: 7850, EA: 1.0e10, EI: 1.0e6, GJ: 1.0e6}
lines:
  - {name: pipe, section: s, start: [0, 0, 0], end: [10, 0, 0], elements: )" +
         std::to_string(elements) + R"(}
modules: {beam: {}}
solver: {residual_tolerance: 1.0e-7, relative_update_tolerance: 1.0e-10}
stages:
  - name: load
    load_steps: )" + std::to_string(steps) + R"(
    boundary_conditions: [{node: pipe.start, fix: all}]
    loads: [{node: pipe.end, )" + load + R"(}]
)";
}

TEST(StaticScenes, CantileverSmallTipLoadMatchesBeamTheory) {
  // P L^3 / 3EI = 1e-3 m for P = 3 N: geometric nonlinearity changes it by ~(delta/L)^2 = 1e-8.
  SceneRun run(parseScene(cantilever(10, "force: [0, 0, -3.0]", 1), "cantilever.yaml"));
  const double deflection = 3.0 * 1000.0 / (3 * 1.0e6);
  EXPECT_NEAR(run.position(run.lastNode()).z(), -deflection, 1e-6 * deflection);
  EXPECT_NEAR(run.position(run.lastNode()).x(), 10.0, 1e-6);
}

TEST(StaticScenes, PrescribedTipMotionOnAFineMeshConvergesInOneStep) {
  // 500 elements of 2 cm; the tip is moved 0.5 m sideways in one load step, the root clamped but
  // free to slide axially (no membrane force). Started with only the tip moved, the last element
  // is stretched to 25 times its length and Newton fails; the step is then solved from the
  // unmoved state, whose first iteration spreads the motion over the beam, instead of being cut
  // back. Reaction 3 EI delta / L^3 = 1500 N, to the geometric nonlinearity, (delta / L)^2.
  std::string text = cantilever(500, "force: [0, 0, 0]", 1);
  text.replace(text.find("[{node: pipe.start, fix: all}]"), 30,
               "[{node: pipe.start, fix: [y, z, rx, ry, rz]}, "
               "{node: pipe.end, displacement: [0, 0, -0.5]}]");
  SceneRun run(parseScene(text, "fine.yaml"));
  EXPECT_EQ(run.figures.at("stage load steps"), 1);
  EXPECT_LE(run.figures.at("stage load newton iterations"), 8);
  EXPECT_NEAR(std::abs(run.figures.at("reaction pipe.end Fz")), 1500.0, 1500.0 * 1e-2);
  EXPECT_NEAR(run.position(run.lastNode()).z(), -0.5, 1e-12);
}

TEST(StaticScenes, EndMomentRollsCantileverIntoFullCircle) {
  SceneRun run(readScene(std::string(PIPELAY_SOURCE_DIR) + "/inputs/cantilever_roll_up.yaml"));
  const double L = 10.0;
  // Tip back at the root, within the solver tolerance.
  EXPECT_LT(run.position(run.lastNode()).norm(), 1e-6 * L);
  // The nodes form a regular polygon of 20 chords of 0.5 m turning 2 pi / 20 each: all on the
  // circle of radius 0.5 / (2 sin(pi / 20)) about their centroid.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int n = 0; n < 20; ++n) centroid += run.position(n) / 20.0;
  const double radius = 0.5 / (2 * std::sin(kPi / 20));
  for (int n = 0; n < 20; ++n)
    EXPECT_NEAR((run.position(n) - centroid).norm(), radius, 1e-6 * L) << "node " << n;
}

double halfCircleTipError(int elements) {
  // M = pi EI / L bends the cantilever into a half circle: tip at (0, 0, 2L/pi) from the root.
  SceneRun run(parseScene(cantilever(elements, "moment: [0, -314159.265358979, 0]", 10), "half.yaml"));
  return (run.position(run.lastNode()) - Eigen::Vector3d(0, 0, 20.0 / kPi)).norm();
}

TEST(StaticScenes, HalfCircleTipConvergesAtSecondOrder) {
  const double e4 = halfCircleTipError(4), e8 = halfCircleTipError(8), e16 = halfCircleTipError(16);
  EXPECT_NEAR(std::log2(e4 / e8), 2.0, 0.1);
  EXPECT_NEAR(std::log2(e8 / e16), 2.0, 0.1);
  EXPECT_LT(e16, 0.02);
}

TEST(StaticScenes, NewtonConvergesQuadraticallyOnLargeRotations) {
  SceneRun run(readScene(std::string(PIPELAY_SOURCE_DIR) + "/inputs/cantilever_roll_up.yaml"));
  // Order of convergence p = log(r_k+1 / r_k) / log(r_k / r_k-1) over the iterations that stay
  // clear of round-off; quadratic convergence gives p close to 2.
  double best = 0;
  for (const SolveReport& report : run.runner->solveReports()) {
    std::vector<double> r{report.initialResidualNorm};
    for (const NewtonIteration& it : report.iterations) r.push_back(it.residualNorm);
    for (size_t k = 1; k + 1 < r.size(); ++k)
      if (r[k + 1] > 1e-9 * r[0] && r[k] < 0.1 * r[0])
        best = std::max(best, std::log(r[k + 1] / r[k]) / std::log(r[k] / r[k - 1]));
  }
  EXPECT_GT(best, 1.8);
}

TEST(StaticScenes, UnloadedCantileverStaysStressFreeThroughRigidRotations) {
  // The root is driven through a sequence of large rotations and a translation; a corotational
  // element must follow rigidly with no internal force (OpenSees issue 1636 is the failure).
  std::string text = R"(
sections:
  - {name: s, outer_diameter: 0.3, wall_thickness: 0.02, youngs_modulus: 2.0e11,
     poisson_ratio: 0.3, density: 7850}
lines:
  - {name: pipe, section: s, start: [1, 2, 3], end: [11, 2, 3], elements: 8}
modules: {beam: {}}
stages:
)";
  const char* rotations[] = {"[2.0, 0, 0]", "[0, 2.5, 0]", "[1.5, 1.5, 1.5]", "[-2.8, 0.3, 0.9]",
                             "[0.1, -3.0, 0.2]"};
  int i = 0;
  for (const char* r : rotations)
    text += "  - {name: turn" + std::to_string(i++) +
            ", load_steps: 4, boundary_conditions: [{node: pipe.start, displacement: [0.5, -1, 2],"
            " rotation: " + r + "}]}\n";
  SceneRun run(parseScene(text, "rigid.yaml"));
  // Final state: root turned by the last rotation vector and displaced by (0.5, -1, 2); every node
  // where that rigid motion puts it, and no support reaction (nothing is loaded).
  const Eigen::Matrix3d R = rotationMatrix(Eigen::Vector3d(0.1, -3.0, 0.2));
  for (int n = 0; n < run.model.nodeCount(); ++n) {
    const Eigen::Vector3d rigid = Eigen::Vector3d(1.5, 1, 5) + R * Eigen::Vector3d(1.25 * n, 0, 0);
    EXPECT_LT((run.position(n) - rigid).norm(), 1e-9) << "node " << n;
  }
  for (const Vector6d& reaction : run.runner->reactions()) EXPECT_LT(reaction.norm(), 1e-3);
}

TEST(StaticScenes, HangingPipeCarriesItsWeightLikeACatenary) {
  SceneRun run(readScene(std::string(PIPELAY_SOURCE_DIR) + "/inputs/hanging_pipe_catenary.yaml"));
  const double w = run.model.sections[0].massPerLength * 9.81, L = 200.0;
  const Vector6d& left = run.runner->reactions()[0];
  const Vector6d& right = run.runner->reactions()[run.lastNode()];
  // Vertical equilibrium is exact: each pin carries half the weight (symmetry).
  EXPECT_NEAR(left[2] + right[2], w * L, 1e-6 * w * L);
  EXPECT_NEAR(left[2], w * L / 2, 1e-6 * w * L);
  EXPECT_NEAR(left[0], -right[0], 1e-6 * w * L);
  // Against the inextensible catenary of the same length and span (a = 67.640 m): the same sag
  // within 0.5 % (the pipe's stretch is 3e-5 and its bending stiffness straightens only the ends) ...
  const double catenarySag = 53.0875, catenaryH = 86054.1;
  double bottom = 0;
  for (int n = 0; n < run.model.nodeCount(); ++n) bottom = std::min(bottom, run.position(n).z());
  EXPECT_NEAR(-bottom, catenarySag, 0.005 * catenarySag);
  // ... and the half span's moment balance about the bottom, H sag + M_mid, equal to the
  // catenary's H sag within 1 %: the bending moment takes over part of what tension carries in a
  // cable, so H itself is lower.
  const ElementResults results = run.runner->elementResults();
  double midMoment = 0;
  for (size_t c = 0; c < results.names.size(); ++c)
    if (results.names[c] == "bending moment node 1")
      midMoment = results.values[c][run.model.elementCount() / 2];
  const double H = -left[0];
  EXPECT_NEAR(H * -bottom + midMoment, catenaryH * catenarySag, 0.01 * catenaryH * catenarySag);
  EXPECT_LT(H, catenaryH);
}

}  // namespace
}  // namespace pipelay
