// The winch and its cable: a weight hanging on a vertical wire that a winch pays out, against the
// closed form of an elastic bar under its own weight and an end load:
//   top tension T = W + w L,  bottom 0 = top - (L + (W L + w L^2 / 2) / EA)
// (w: the wire's weight per unstretched metre, L: its unstretched length). Linear elements under a
// uniform load give the exact nodal displacements of a bar, so the comparison is to round-off.
#include <gtest/gtest.h>

#include <cmath>

#include "io/scene_reader.h"
#include "model/build_model.h"
#include "scene_run.h"

namespace pipelay {
namespace {

constexpr double kPi = 3.14159265358979323846;

// 50 m of 40 mm steel wire (A = pi/4 (D^2 - d^2)), 20 kN hanging from it; `third`: a last stage.
std::string hangingWire(const std::string& third) {
  return R"(
sections:
  - {name: wire, outer_diameter: 0.04, wall_thickness: 0.0199, youngs_modulus: 1.0e11,
     poisson_ratio: 0.3, density: 7850, EI: 100.0, GJ: 100.0}
lines:
  - name: cable
    start: [0, 0, -50]
    end: [0, 0, 0]
    segments:
      - {name: wire, section: wire, length: 50, elements: 10}
modules: {beam: {}, gravity: {}}
stages:
  - name: hang
    load_steps: 2
    boundary_conditions:
      - {node: cable.end, fix: all}
      - {node: cable.start, fix: [x, y, rz]}
    loads:
      - {node: cable.start, force: [0, 0, -20000]}
)" + third;
}

const char* kBoundary = R"(
    boundary_conditions:
      - {node: cable.end, fix: all}
      - {node: cable.start, fix: [x, y, rz]}
    loads:
      - {node: cable.start, force: [0, 0, -20000]}
)";

struct ClosedForm {
  double tension, bottom, EA;
};

ClosedForm hanging(double length) {
  const double area = kPi / 4 * (0.04 * 0.04 - 0.0002 * 0.0002);
  const double w = 7850 * area * 9.81, EA = 1.0e11 * area, W = 20000;
  return {W + w * length, -(length + (W * length + w * length * length / 2) / EA), EA};
}

TEST(Winch, PayingOutInAStaticStageMatchesTheHangingBar) {
  SceneRun run(parseScene(hangingWire("  - name: pay_out\n    load_steps: 4\n"
                                      "    winch: {segment: cable.wire, pay_out: 20}" +
                                      std::string(kBoundary)),
                          "winch.yaml"));
  const ClosedForm expected = hanging(70);
  EXPECT_NEAR(run.figures.at("stage pay_out winch cable.wire length"), 70, 1e-12);
  EXPECT_NEAR(run.figures.at("stage pay_out winch cable.wire tension") * 1e3, expected.tension,
              1e-9 * expected.tension);
  EXPECT_NEAR(run.position(0).z(), expected.bottom, 1e-9);
  // Paying in again brings it back to the first stage's state.
  SceneRun back(parseScene(hangingWire("  - name: pay_out\n    load_steps: 4\n"
                                       "    winch: {segment: cable.wire, pay_out: 20}" +
                                       std::string(kBoundary) +
                                       "  - name: pay_in\n    load_steps: 4\n"
                                       "    winch: {segment: cable.wire, pay_out: -20}" +
                                       std::string(kBoundary)),
                           "winch.yaml"));
  EXPECT_NEAR(back.position(0).z(), hanging(50).bottom, 1e-9);
}

TEST(Winch, PayingOutAtConstantSpeedLowersTheWeightAsTheClosedFormSays) {
  // 0.25 m/s for 40 s: 10 m more. The weight descends at the winch's speed, so (its inertia
  // aside, nothing accelerates once the start has died out under HHT's damping) the wire carries
  // the static load of its current length.
  SceneRun run(parseScene(hangingWire("  - name: lower\n    type: dynamic\n    duration: 40\n"
                                      "    time_step: 0.1\n    alpha: -0.3\n"
                                      "    winch: {segment: cable.wire, speed: 0.25}" +
                                      std::string(kBoundary)),
                          "winch.yaml"));
  const ClosedForm expected = hanging(60);
  EXPECT_NEAR(run.figures.at("stage lower winch cable.wire length"), 60, 1e-9);
  EXPECT_NEAR(run.figures.at("stage lower winch cable.wire tension") * 1e3, expected.tension,
              1e-6 * expected.tension);
  EXPECT_NEAR(run.position(0).z(), expected.bottom, 1e-6);
  // d(bottom)/dt = -v (1 + T / EA): the paid-out wire stretches under the top tension too.
  EXPECT_NEAR(run.runner->configuration().velocity[0][2],
              -0.25 * (1 + expected.tension / expected.EA), 1e-6);
}

}  // namespace
}  // namespace pipelay
