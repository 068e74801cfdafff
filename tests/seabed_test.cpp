// Seabed contact and friction (formulation.md §6): the node force against finite differences, a
// pipe resting on the seabed against its weight, and the friction loop against Coulomb's law.
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "catalogue.h"
#include "io/scene_reader.h"
#include "model/build_model.h"
#include "seabed/seabed.h"
#include "scene_run.h"
#include "stages/stage_runner.h"

namespace pipelay {
namespace {

TEST(Seabed, NodeForceTangentMatchesCentralDifferenceInStickAndSlip) {
  const SeabedSurface surfaces[] = {
      SeabedSurface::flat(-50),
      SeabedSurface::plane(Eigen::Vector3d(0, 0, -50), Eigen::Vector3d(0.1, -0.2, 1)),
      SeabedSurface::profile(0, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 1, 0), {-100, 0, 100},
                             {40, 50, 45})};
  const Eigen::Vector3d a = Eigen::Vector3d(1, 0.2, 0).normalized();
  const Eigen::Vector3d l = Eigen::Vector3d::UnitZ().cross(a);
  // The paper's stick stiffness mu p, and mu F_n / d_m (F_n then enters the stick force too).
  const FrictionCoefficients frictions[] = {{0.3, 0.6}, {0.3, 0.6, 0.012}};
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  int stick = 0, slip = 0;
  for (const FrictionCoefficients& mu : frictions)
  for (const SeabedSurface& seabed : surfaces)
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Vector3d x(10 * u(rng), 10 * u(rng), -50 + 0.16 - 0.01 * (1.5 + u(rng)));
      const Eigen::Vector3d anchor = x + Eigen::Vector3d(0.02 * u(rng), 0.02 * u(rng), 0);
      const NodeContact c = nodeContact(x, seabed, 1e6, 0.16, mu, anchor, a, l);
      if (!c.touching) continue;
      (c.slipping ? slip : stick)++;
      Eigen::Matrix3d fd;
      const double h = 1e-8;
      for (int j = 0; j < 3; ++j) {
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d[j] = h;
        fd.col(j) = (nodeContact(x + d, seabed, 1e6, 0.16, mu, anchor, a, l).force -
                     nodeContact(x - d, seabed, 1e6, 0.16, mu, anchor, a, l).force) / (2 * h);
      }
      EXPECT_LT((fd - c.dForce).norm(), 1e-6 * c.dForce.norm()) << "trial " << trial;
    }
  EXPECT_GT(stick, 6);  // both regimes were exercised
  EXPECT_GT(slip, 6);
}

const char* kResting = R"(
sections:
  - {name: s, outer_diameter: 0.32385, wall_thickness: 0.0175, youngs_modulus: 207.0e9,
     poisson_ratio: 0.3, density: 7700}
lines:
  - {name: pipe, section: s, start: [0, 0, -49.85], end: [200, 0, -49.85], elements: 20}
environment: {water_depth: 50}
modules:
  beam: {}
  gravity: {}
  buoyancy: {}
  seabed: {penalty: 1.0e8}
solver: {relative_update_tolerance: 1.0e-12}
stages:
  - name: settle
    load_steps: 2
    boundary_conditions:
      - {node: pipe.start, fix: [x, y, rx]}
      - {node: pipe.end, fix: [y]}
)";

TEST(Seabed, RestingPipePenetratesByItsSubmergedWeightOverThePenalty) {
  SceneRun run(parseScene(kResting, "resting.yaml"));
  const PipeSection& s = run.model.sections[0];
  const double submergedWeight = (s.massPerLength * 9.81 - s.outerArea() * 1025 * 9.81) * 10.0;
  // The middle node, 100 m from either end, where the end effects (a beam on springs with
  // decay length (4 EI L_e / p)^(1/4) = 2 m) have died out.
  const double z = run.runner->configuration().position[10].z();
  const double penetration = -50 - (z - 0.5 * s.outerDiameter);
  EXPECT_NEAR(penetration, submergedWeight / 1.0e8, 1e-9);
}

// A 10 m pipe held on the seabed at a set penetration (so its normal force is N = p * 0.02 m =
// 2000 N per node) and moved sideways through the lateral positions of `path`, one stage each,
// rotations and x held, after a first stage that only presses it down. Returns the lateral support
// reaction per node at the end.
double lateralReaction(const std::vector<double>& path, const std::string& friction = "") {
  // Axis at z = -49.8, seabed at -50, radius 0.161925: this drop gives 0.02 m of penetration.
  const std::string dz = "-0.058075";
  std::string text = R"(
sections:
  - {name: s, outer_diameter: 0.32385, wall_thickness: 0.0175, youngs_modulus: 207.0e9,
     poisson_ratio: 0.3, density: 7700}
lines:
  - {name: pipe, section: s, start: [0, 0, -49.8], end: [10, 0, -49.8], elements: 1}
environment: {water_depth: 50}
modules:
  beam: {}
  seabed: {penalty: 1.0e5, lateral_friction: 0.5FRICTION}
solver: {relative_update_tolerance: 1.0e-12}
stages:
)";
  text.replace(text.find("FRICTION"), 8, friction);
  // First pressed into the seabed, then moved sideways.
  std::vector<double> ys{0.0};
  ys.insert(ys.end(), path.begin(), path.end());
  int i = 0;
  for (double y : ys)
    text += "  - name: move" + std::to_string(i++) + "\n    load_steps: 4\n" +
            "    boundary_conditions:\n      - {node: pipe.all, fix: [rx, ry, rz]}\n" +
            "      - {node: pipe.all, displacement: [0, " + std::to_string(y) + ", " + dz + "]}\n";
  SceneRun run(parseScene(text, "friction.yaml"));
  return run.runner->reactions()[0][1];
}

// Coulomb's closed form along a path of lateral positions, segment by segment: a spring of
// `stiffness` to an anchor that yields at `slipForce`, against the pipe's lateral reaction after
// each stage (`friction`: more seabed keys).
void expectCoulombLoop(const std::vector<double>& path, double stiffness, double slipForce,
                       const std::string& friction = "") {
  double anchor = 0;
  for (size_t k = 0; k < path.size(); ++k) {
    double f = stiffness * (path[k] - anchor);
    if (std::abs(f) > slipForce) {
      f = std::copysign(slipForce, f);
      anchor = path[k] - f / stiffness;
    }
    const std::vector<double> prefix(path.begin(), path.begin() + k + 1);
    EXPECT_NEAR(lateralReaction(prefix, friction), f, 1e-6 * slipForce) << "after stage " << k;
  }
}

TEST(Seabed, FrictionSticksBelowMuNAndSlipsAboveAlongTheClosedFormLoop) {
  // Stick stiffness mu p = 5e4 N/m, slip force mu N = 1000 N: the spring to the anchor yields at
  // 0.02 m. Out to +0.01 (stick), +0.05 (slip), back to 0 (reversed: unloads, then slips back),
  // -0.05 (slip), +0.01 (slips forward again).
  expectCoulombLoop({0.01, 0.05, 0.0, -0.05, 0.01}, 0.5 * 1e5, 0.5 * 1e5 * 0.02);
}

TEST(Seabed, MobilisationDistanceSetsWhereFrictionIsFullyMobilised) {
  // mu N = 1000 N mobilised after d_m = 0.03 m whatever the penalty: stick stiffness
  // mu N / d_m = 3.33e4 N/m. Out to +0.02 (stick), +0.05 (slip), back to 0 (unloads, slips back).
  const double slipForce = 0.5 * 1e5 * 0.02;
  expectCoulombLoop({0.02, 0.05, 0.0}, slipForce / 0.03, slipForce, ", mobilisation_distance: 0.03");
}

}  // namespace
}  // namespace pipelay

namespace pipelay {
namespace {

// The resting pipe of the penetration test on other seabeds that put the bed at the same place.
double middleNodeZ(const std::string& seabed) {
  std::string text = kResting;
  const std::string flat = "seabed: {penalty: 1.0e8}";
  text.replace(text.find(flat), flat.size(), "seabed: {penalty: 1.0e8, " + seabed + "}");
  SceneRun run(parseScene(text, "bed.yaml"));
  return run.runner->configuration().position[10].z();
}

TEST(Seabed, PlaneAndProfileSeabedsAgreeWithTheFlatOneWhereTheyCoincide) {
  const double flat = middleNodeZ("");
  EXPECT_NEAR(middleNodeZ("plane_point: [0, 0, -50], plane_normal: [0, 0, 1]"), flat, 1e-9);
  // A profile that is flat at 50 m under the pipe, and deeper beyond it.
  EXPECT_NEAR(middleNodeZ("profile_distance: [-100, 0, 200, 300], profile_depth: [80, 50, 50, 70]"),
              flat, 1e-9);
}

TEST(Seabed, PipeOnASlopedPlaneIsPushedAlongItsNormal) {
  // A 5 % cross-slope (normal tilted in y), no friction: the contact force on a node lies along
  // the plane's normal (horizontal over vertical part = the slope), of size penalty x penetration.
  const Eigen::Vector3d normal = Eigen::Vector3d(0, -0.05, 1).normalized();
  const NodeContact c = nodeContact(Eigen::Vector3d(0, 0, -49.9), SeabedSurface::plane(
                                        Eigen::Vector3d(0, 0, -50), normal),
                                    1e8, 0.161925, {}, Eigen::Vector3d::Zero(),
                                    Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  ASSERT_TRUE(c.touching);
  EXPECT_NEAR(c.force.y() / c.force.z(), -0.05, 1e-12);
  EXPECT_NEAR(c.force.norm(), 1e8 * (0.161925 - normal.dot(Eigen::Vector3d(0, 0, 0.1))), 1e-3);
}

// The slope scene of the prediction tests: `elements` elements over 40 m.
Scene slopeScene(int elements) {
  return parseScene(R"(
sections:
  - {name: s, outer_diameter: 0.32385, wall_thickness: 0.0175, youngs_modulus: 207.0e9,
     poisson_ratio: 0.3, density: 7700}
lines:
  - {name: pipe, section: s, start: [0, 0, -49.8], end: [40, 0, -49.8], elements: )" +
                        std::to_string(elements) + R"(}
environment: {water_depth: 50}
modules:
  seabed: {penalty: 1.0e8, plane_point: [0, 0, -50], plane_normal: [0, -0.05, 1]}
stages:
  - {name: s, boundary_conditions: [{node: pipe.start, fix: all}]}
)", "slope.yaml");
}

// A time step's first iterate (PhysicsModule::correctPrediction) on a 5 % cross-slope: a node in
// contact moves along the plane's normal by at most its penetration, either way, one above the
// seabed comes down onto it at most, and every other part of the prediction stays: along the
// plane, rotations, and a normal motion within those bounds.
TEST(Seabed, PredictionMovesContactNodesAlongTheNormalByAtMostTheirPenetration) {
  const Scene scene = slopeScene(4);  // 10 m elements: 12 EI / L^3 = 4.9e5 N/m, below the penalty
  const Model model = buildModel(scene);
  Environment environment = scene.environment;
  const auto seabed =
      findModule("seabed")->create(scene.modules.front().second, model, environment);
  const Eigen::Vector3d normal = Eigen::Vector3d(0, -0.05, 1).normalized();
  const double radius = 0.32385 / 2;
  // Node 0: 1 mm into the seabed, predicted 4 mm further in; 1: 2 mm above, predicted 5 mm down;
  // 2: 2 mm above, 1 mm down; 3: 2 mm in, 3 mm up; 4: 2 mm in, 1 mm in.
  const int nodes = 5;
  Configuration start = Configuration::reference(model);
  const double gaps[] = {-1e-3, 2e-3, 2e-3, -2e-3, -2e-3};
  for (int n = 0; n < nodes; ++n)
    start.position[n] = Eigen::Vector3d(10 * n, 0, -50) + (radius + gaps[n]) * normal;
  std::vector<double> increment(6 * nodes);
  const Eigen::Vector3d sideways(0.03, 0.02, 0);
  const Eigen::Vector3d along = sideways - normal.dot(sideways) * normal;  // in the plane
  const double normalParts[] = {-4e-3, -5e-3, -1e-3, 3e-3, -1e-3};
  for (int n = 0; n < nodes; ++n) {
    Eigen::Map<Eigen::Vector3d>(increment.data() + 6 * n) = along + normalParts[n] * normal;
    for (int i = 3; i < 6; ++i) increment[6 * n + i] = 0.1 * i;
  }
  const std::vector<double> predicted = increment;
  const std::vector<int> none;
  seabed->correctPrediction({model, start, environment, none, 1.0}, increment);
  const double expected[] = {-1e-3, -2e-3, -1e-3, 2e-3, -1e-3};  // the normal parts to keep
  for (int n = 0; n < nodes; ++n) {
    const Eigen::Vector3d d = Eigen::Map<const Eigen::Vector3d>(increment.data() + 6 * n);
    // 1e-14: round-off of gaps of millimetres at 50 m from the origin.
    EXPECT_NEAR(normal.dot(d), expected[n], 1e-14) << "node " << n;
    EXPECT_NEAR((d - normal.dot(d) * normal - along).norm(), 0, 1e-15) << "node " << n;
    for (int i = 3; i < 6; ++i) EXPECT_EQ(increment[6 * n + i], predicted[6 * n + i]);
  }
}

// Where the pipe's bending is stiffer than the penalty (0.1 m elements: 12 EI / L^3 = 4.9e11 N/m
// against 1e8), it carries the nodes' normal motion: the prediction stays as it is, a node in
// contact predicted 4 mm deeper included.
TEST(Seabed, PredictionStaysWhereThePipesBendingIsStifferThanThePenalty) {
  const Scene scene = slopeScene(400);
  const Model model = buildModel(scene);
  Environment environment = scene.environment;
  const auto seabed =
      findModule("seabed")->create(scene.modules.front().second, model, environment);
  const Eigen::Vector3d normal = Eigen::Vector3d(0, -0.05, 1).normalized();
  Configuration start = Configuration::reference(model);
  start.position[200] = Eigen::Vector3d(20, 0, -50) + (0.32385 / 2 - 1e-3) * normal;
  std::vector<double> increment(6 * model.nodeCount(), 0.0);
  Eigen::Map<Eigen::Vector3d>(increment.data() + 6 * 200) = -4e-3 * normal;
  const std::vector<double> predicted = increment;
  const std::vector<int> none;
  seabed->correctPrediction({model, start, environment, none, 1.0}, increment);
  EXPECT_EQ(increment, predicted);
}

}  // namespace
}  // namespace pipelay
