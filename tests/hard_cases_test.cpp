// Hard cases that must stay numerically stable (converge, or cut the step back and say why;
// never NaN, never a silent wrong answer): a near-vertical pipe in deep water, its wall in
// compression from the pressure at 1 km, whose top rides a vessel in a steep sea with the waves
// passing through its top element.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "io/scene_reader.h"
#include "model/build_model.h"
#include "stages/stage_runner.h"

namespace pipelay {
namespace {

constexpr double kGravity = 9.81, kWaterDensity = 1025;

// 1000 m of the J-lay's pipe (Table 4's section, empty, capped ends), 50 elements of 20 m,
// hanging straight down from a hang-off point 10 m above the water on a box-hull vessel to 10 m
// above the seabed of 1000 m deep water; the top's twist held. The static stage hangs it under its
// weight and buoyancy; with `duration` > 0 a dynamic stage follows (HHT-alpha at `dt`): a regular
// wave 10 m high at 8 s (100 m long: steepness 1/10, 70 % of the breaking limit 1/7) along the
// lay direction, ramped in over 8 s, heaves and surges the hang-off point (the vessel's reference
// point, on a box hull), and a 0.5 m/s current (the hydrodynamics module, from the dynamic stage
// on) starts to push the pipe aside, off the vertical. Trough and crest (-5 m, +5 m) both cut the
// top element (from +10 m to -10 m).
std::string deepWaterScene(double dt, double duration) {
  std::string text = R"(
sections:
  - {name: s, outer_diameter: 0.32385, wall_thickness: 0.0175, youngs_modulus: 207.0e9,
     poisson_ratio: 0.3, density: 7700}
lines:
  - {name: pipe, section: s, start: [0, 0, -990], end: [0, 0, 10], elements: 50}
environment: {water_depth: 1000}
modules:
  beam: {}
  gravity: {}
  buoyancy: {}
  waves: {type: regular, height: 10.0, period: 8.0, direction: 0, ramp: 8}
  vessel: {reference: [0, 0, 10], length: 140, beam: 30, draught: 8, kg: 10}
  hydrodynamics: {drag_coefficient: 1.0, added_mass_coefficient: 1.0, current_speed: 0.5}
solver:
  newton: modified
stages:
  - name: hang
    load_steps: 4
    inactive_modules: [hydrodynamics]
    boundary_conditions:
      - {node: pipe.end, follow_vessel: true, fix: [rz]}
)";
  if (duration > 0)
    text += R"(  - name: sea
    type: dynamic
    duration: )" + std::to_string(duration) + R"(
    time_step: )" + std::to_string(dt) + R"(
    alpha: -0.3
    boundary_conditions:
      - {node: pipe.end, follow_vessel: true, fix: [rz]}
)";
  return text;
}

TEST(HardCases, DeepWaterPipeHangsOnItsWeightLessArchimedesWithItsWallInCompression) {
  const Scene scene = parseScene(deepWaterScene(0, 0), "deep_water.yaml");
  const Model model = buildModel(scene);
  Timers timers;
  StageRunner runner(scene, model, timers);
  RunOptions options;
  options.quiet = true;
  runner.run(options);
  const Configuration& c = runner.configuration();
  const PipeSection& section = model.sections[0];
  const double weightPerMetre = section.massPerLength * kGravity;
  const double buoyancyPerMetre = kWaterDensity * kGravity * section.outerArea();
  // Archimedes for a closed body: the support holds the weight less rho g times the volume under
  // the still water, that of the stretched pipe (each element's chord below z = 0).
  double wet = 0;
  for (const BeamElement& e : model.elements) {
    const Eigen::Vector3d &a = c.position[e.node[0]], &b = c.position[e.node[1]];
    const double length = (b - a).norm();
    if (b.z() <= 0) wet += length;
    else if (a.z() < 0) wet += length * -a.z() / (b.z() - a.z());
  }
  const double held = weightPerMetre * 1000.0 - buoyancyPerMetre * wet;
  EXPECT_NEAR(runner.reactions().back()[2], held, 1e-5 * held);
  // The wall at the bottom element's middle carries the weight of the 10 m below it against the
  // water's push on the capped end, 990 m down: -807 kN, a compression the effective tension
  // (+4.4 kN) does not show. The pipe hangs straight all the same.
  const ElementResults results = runner.elementResults();
  const auto column = [&](const std::string& name) -> const std::vector<double>& {
    return results.values[std::find(results.names.begin(), results.names.end(), name) - results.names.begin()];
  };
  const double bottomDepth = -c.position.front().z(), middleDepth = -0.5 * (c.position[0] + c.position[1]).z();
  const double wall = weightPerMetre * (bottomDepth - middleDepth) - buoyancyPerMetre * bottomDepth;
  EXPECT_NEAR(column("wall tension").front(), wall, 1e-3 * std::abs(wall));
  EXPECT_LT(wall, -8e5);
  EXPECT_NEAR(column("effective tension").front(), wall + buoyancyPerMetre * middleDepth,
              1e-3 * std::abs(wall));
  for (const Eigen::Vector3d& x : c.position) EXPECT_LT(std::hypot(x.x(), x.y()), 1e-6);
}

// The dynamic stage of deepWaterScene: the bottom end's and the middle node's positions after
// every accepted step, and what the solver did.
struct DeepRun {
  std::vector<double> time;
  std::vector<Eigen::Vector3d> bottom, middle;
  bool finite = true;
  size_t failedSolves = 0;
  size_t worstFirstSecond = 0, worstLater = 0;  // Newton iterations of a step
};

DeepRun runDeepWater(double dt, double duration) {
  const Scene scene = parseScene(deepWaterScene(dt, duration), "deep_water.yaml");
  const Model model = buildModel(scene);
  Timers timers;
  StageRunner runner(scene, model, timers);
  DeepRun run;
  RunOptions options;
  options.quiet = true;
  options.onStep = [&](const Configuration& c) {
    if (c.time <= 0) return;  // the static stage's steps
    for (const Eigen::Vector3d& x : c.position) run.finite = run.finite && x.allFinite();
    run.time.push_back(c.time);
    run.bottom.push_back(c.position.front());
    run.middle.push_back(c.position[c.position.size() / 2]);
  };
  runner.run(options);
  // The dynamic stage's solves are the last ones: its accepted steps and any that failed.
  const std::vector<SolveReport>& reports = runner.solveReports();
  const size_t first = reports.size() - run.time.size();
  for (size_t k = first; k < reports.size(); ++k) {
    size_t& worst = run.time[k - first] <= 1.0 ? run.worstFirstSecond : run.worstLater;
    worst = std::max(worst, reports[k].iterations.size());
  }
  for (const SolveReport& r : reports) run.failedSolves += !r.converged;
  return run;
}

// Root mean square over a's steps at t >= from of the distance between a's and b's positions,
// b at a finer step that has a's times among its own.
double rmsDistance(const DeepRun& a, const DeepRun& b, double from,
                   std::vector<Eigen::Vector3d> DeepRun::*positions) {
  double sum = 0;
  int count = 0;
  for (size_t k = 0; k < a.time.size(); ++k) {
    if (a.time[k] < from) continue;
    const size_t j = std::lower_bound(b.time.begin(), b.time.end(), a.time[k] - 1e-9) - b.time.begin();
    sum += ((a.*positions)[k] - (b.*positions)[j]).squaredNorm();
    ++count;
  }
  return std::sqrt(sum / count);
}

TEST(HardCases, NearVerticalPipeInDeepWaterRidesASteepSea) {
  // 32 s: the 8 s ramp and three waves more. Every step must converge at every time step, without
  // a cut-back (which the stage would have made and reported: none is needed here, so one
  // appearing means the solver got worse), and stay finite.
  const double duration = 32;
  std::vector<DeepRun> runs;
  for (double dt : {0.2, 0.1, 0.05, 0.025}) runs.push_back(runDeepWater(dt, duration));
  for (const DeepRun& run : runs) {
    EXPECT_TRUE(run.finite);
    ASSERT_FALSE(run.time.empty());
    EXPECT_NEAR(run.time.back(), duration, 1e-9);
    EXPECT_EQ(run.failedSolves, 0u);
    // Measured: 5-8 in the first second, where the current comes on at once, 4 at most later.
    EXPECT_LE(run.worstFirstSecond, 10u);
    EXPECT_LE(run.worstLater, 5u);
  }
  // Not a silent wrong answer: the motion converges with the time step. Against dt = 0.025 s,
  // after the ramp, the bottom end's and the middle's distances fall 2.8-3.3 times per halving
  // (measured; HHT's second order, less what its damping takes from the pipe's own modes at
  // each step): at least twice, and below 1 cm at the scenes' 0.1 s (5.3 and 3.3 mm).
  const DeepRun& reference = runs.back();
  for (auto positions : {&DeepRun::bottom, &DeepRun::middle}) {
    const double e02 = rmsDistance(runs[0], reference, 12, positions);
    const double e01 = rmsDistance(runs[1], reference, 12, positions);
    const double e005 = rmsDistance(runs[2], reference, 12, positions);
    EXPECT_GT(e02, 2 * e01);
    EXPECT_GT(e01, 2 * e005);
    EXPECT_LT(e01, 0.01);
  }
  // And there is motion to converge: the current has pushed the bottom end 12.9 m downstream,
  // and the vessel heaves it by a metre (1.04 m at most).
  const Eigen::Vector3d drift = reference.bottom.back() - reference.bottom.front();
  EXPECT_GT(drift.x(), 5.0);
  double heave = 0;
  for (const Eigen::Vector3d& x : reference.bottom)
    heave = std::max(heave, std::abs(x.z() - reference.bottom.front().z()));
  EXPECT_GT(heave, 0.5);
}

}  // namespace
}  // namespace pipelay
