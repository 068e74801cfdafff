// The paper's dynamic J-lay (Section 8.5, inputs/paper/jlay_dynamic_8_5.yaml): the encounter-angle
// check against mirror symmetry, the run's numerical health over the whole 180 s, and in a
// steeper sea.
#include <gtest/gtest.h>

#include <cmath>

#include "io/scene_reader.h"
#include "model/build_model.h"
#include "stages/stage_runner.h"
#include "test_files.h"

namespace pipelay {
namespace {

const std::string kScene = std::string(PIPELAY_SOURCE_DIR) + "/inputs/paper/jlay_dynamic_8_5.yaml";

struct LayRun {
  std::vector<Configuration> states;  // after every time step
  std::vector<SolveReport> reports;
  std::vector<Eigen::Vector3d> reference;
};

LayRun run(const std::string& text, int threads = 1) {
  const Scene scene = parseScene(text, kScene);
  const Model model = buildModel(scene);
  Timers timers;
  StageRunner runner(scene, model, timers, threads);
  LayRun out;
  RunOptions options;
  options.quiet = true;
  options.onStep = [&](const Configuration& c) {
    if (c.time > 0) out.states.push_back(c);
  };
  runner.run(options);
  out.reports = runner.solveReports();
  out.reference = model.referencePosition;
  return out;
}

TEST(JLayDynamic, TwoThreadsGiveTheSameStatesBitForBit) {
  // Every row of the residual and Jacobian is summed in the same order on one thread and on two
  // (StaticProblem), and the sea sampled at each step's start is the same at every node whichever
  // thread sampled it (WorkerRanges), so every state must be equal to the last bit: 5 s of lay,
  // with the seabed's step-end part, Morison, buoyancy in waves, and the vessel.
  const std::string text = replaced(fileText(kScene), "duration: 180", "duration: 5");
  const LayRun one = run(text, 1), two = run(text, 2);
  ASSERT_EQ(one.states.size(), 50u);
  ASSERT_EQ(two.states.size(), one.states.size());
  for (size_t k = 0; k < one.states.size(); ++k)
    for (size_t n = 0; n < one.reference.size(); ++n) {
      ASSERT_EQ(one.states[k].position[n], two.states[k].position[n]) << "step " << k << " node " << n;
      ASSERT_EQ(one.states[k].rotation[n].coeffs(), two.states[k].rotation[n].coeffs())
          << "step " << k << " node " << n;
    }
}

TEST(JLayDynamic, SeaFromTheMirrorHeadingMirrorsTheLateralMotion) {
  // 110 and 250 degrees are mirror images about the lay direction x (the box hull's RAOs are
  // symmetric, the pipe lies in the x-z plane): u_y must change sign, u_x and u_z stay, at every
  // node and step: the paper's check that the lateral drift reverses, made exact. 40 s is past
  // the 20 s ramp, long enough for the touchdown zone to slide sideways.
  std::string text = replaced(fileText(kScene), "duration: 180", "duration: 40");
  const LayRun a = run(text);
  const LayRun b = run(replaced(text, "direction: 110", "direction: 250"));
  ASSERT_EQ(a.states.size(), 400u);
  ASSERT_EQ(b.states.size(), a.states.size());
  double worst = 0, lateral = 0;
  for (size_t k = 0; k < a.states.size(); ++k)
    for (size_t n = 0; n < a.reference.size(); ++n) {
      const Eigen::Vector3d& p = a.states[k].position[n];
      const Eigen::Vector3d& q = b.states[k].position[n];
      worst = std::max({worst, std::abs(p.x() - q.x()), std::abs(p.y() + q.y()),
                        std::abs(p.z() - q.z())});
      lateral = std::max(lateral, std::abs(p.y()));
    }
  // Round-off only (the solve is not bit-for-bit symmetric): 1e-6 m against metres of motion.
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(lateral, 0.1);  // there is lateral motion to mirror
}

// The seabed's stiff penalty contact (2 pi sqrt(m / p) = 0.023 s per node) is neither resolved
// nor swamped at dt = 0.05 s: with the contact force HHT-averaged like the others, the average
// carried it into the steps after a node had left the bed, and node A bounced up to 0.6 m after
// 45 s while every step converged. At the step's end (PhysicsModule::actsAtStepEnd) it rests.
TEST(JLayDynamic, HalfTheTimeStepKeepsThePipeOnTheSeabed) {
  std::string text = replaced(fileText(kScene), "time_step: 0.1", "time_step: 0.05");
  const LayRun r = run(replaced(text, "duration: 180", "duration: 70"));
  ASSERT_EQ(r.states.size(), 1400u);
  const double rest = r.states.front().position[3].z();
  double lift = 0;
  for (const Configuration& c : r.states) lift = std::max(lift, std::abs(c.position[3].z() - rest));
  EXPECT_LT(lift, 1e-3);
}

// The scene's modified Newton against full Newton over 30 s (300 steps): the same motion within
// what the relative-update tolerance allows, 1e-8 of |d| (~300 m) per step, ~3 um, over 300 steps
// (1 mm; 0.5 mm asserted, three times what it is), and fewer new tangents than time steps and a
// half.
TEST(JLayDynamic, ModifiedNewtonFollowsFullNewtonWithFewerTangents) {
  const std::string text = replaced(fileText(kScene), "duration: 180", "duration: 30");
  const LayRun full = run(replaced(text, "newton: modified", "newton: full"));
  const LayRun modified = run(text);
  ASSERT_EQ(full.states.size(), 300u);
  ASSERT_EQ(modified.states.size(), 300u);
  double largest = 0;
  for (size_t k = 0; k < 300; ++k)
    for (size_t n = 0; n < full.states[k].position.size(); ++n)
      largest = std::max(largest, (full.states[k].position[n] - modified.states[k].position[n]).norm());
  EXPECT_LT(largest, 0.5e-3);  // 0.15 mm, early in the sea's ramp
  EXPECT_GT(largest, 0.0);  // the two really are different solvers
  auto tangents = [](const LayRun& r) {
    int count = 0;
    for (size_t k = r.reports.size() - 300; k < r.reports.size(); ++k)
      for (const NewtonIteration& it : r.reports[k].iterations) count += it.newTangent;
    return count / 300.0;
  };
  EXPECT_LT(tangents(modified), 1.5);
  EXPECT_GE(tangents(full), 2.0);  // full Newton: a new tangent in each of 2 or more iterations
}

TEST(JLayDynamic, WholeLayConvergesEveryStepWithoutBouncingOffTheSeabed) {
  const LayRun r = run(fileText(kScene));
  ASSERT_EQ(r.states.size(), 1800u);  // no step failed for good
  // Newton on every step of the lay stage (the last 1800 reports): few iterations (the scene's
  // modified Newton takes 1.6, 1.07 of them with a new tangent); the paper needs 2-3 per step.
  int total = 0, most = 0;
  for (size_t k = r.reports.size() - 1800; k < r.reports.size(); ++k) {
    const int n = static_cast<int>(r.reports[k].iterations.size());
    total += n;
    most = std::max(most, n);
  }
  EXPECT_LT(total / 1800.0, 3.5);
  EXPECT_LE(most, 8);
  // Node A (3, 30 m from the anchored end) rests on the seabed throughout: its axis stays within
  // 1 mm of the resting height (the penalty sinks it by its weight / 1e8 N/m, micrometres). With
  // alpha = -0.1 it bounces up to a metre (see the scene's notes).
  const double rest = r.states.front().position[3].z();
  double lift = 0;
  for (const Configuration& c : r.states) lift = std::max(lift, std::abs(c.position[3].z() - rest));
  EXPECT_LT(lift, 1e-3);
  for (const Configuration& c : r.states)
    for (const Eigen::Vector3d& x : c.position) ASSERT_TRUE(x.allFinite());
}

TEST(JLayDynamic, SteepIrregularSeaConvergesEveryStepAndTheTouchdownSwitches) {
  // A hard case of the same lay: a JONSWAP sea twice as high and steeper than the paper's (Hs =
  // 6 m, Tp = 9 s: Hs over the peak wavelength 1/21, against 3 m and ~1/40), from 150 degrees,
  // ramped in over 10 s; 120 s. The vessel's motions double, the top's elements cross the surface
  // at every wave and the touchdown moves from node to node, contact switching on and off.
  std::string text = replaced(fileText(kScene), "duration: 180", "duration: 120");
  text = replaced(text, "{type: pierson_moskowitz, hs: 3.0, tz: 7.0, direction: 110, components: 100, seed: 2019, ramp: 20}",
                  "{type: jonswap, hs: 6.0, tp: 9.0, gamma: 3.3, direction: 150, components: 100, seed: 7, ramp: 10}");
  const LayRun r = run(text);
  ASSERT_EQ(r.states.size(), 1200u);  // every step at full length: none was cut back
  int total = 0, most = 0;
  for (size_t k = r.reports.size() - 1200; k < r.reports.size(); ++k) {
    ASSERT_TRUE(r.reports[k].converged);
    const int n = static_cast<int>(r.reports[k].iterations.size());
    total += n;
    most = std::max(most, n);
  }
  EXPECT_LT(total / 1200.0, 3.0);  // measured 2.13 (the paper's sea: 1.58)
  EXPECT_LE(most, 8);              // measured 5
  // Each node's gap to the seabed (z = -50, the pipe's radius 0.162 m): how often it changes sign
  // (the node lands or lifts off), and the deepest penetration.
  const double seabed = -50, radius = 0.5 * 0.32385;
  int switches = 0;
  double deepest = 0;
  for (size_t n = 0; n < r.reference.size(); ++n) {
    bool wasInContact = false;
    for (size_t k = 0; k < r.states.size(); ++k) {
      ASSERT_TRUE(r.states[k].position[n].allFinite());
      const double gap = r.states[k].position[n].z() - seabed - radius;
      deepest = std::min(deepest, gap);
      if (k > 0 && (gap < 0) != wasInContact) ++switches;
      wasInContact = gap < 0;
    }
  }
  EXPECT_GT(switches, 20);  // measured 108
  // No node goes through the seabed: 0.24 mm at most (measured), 1 mm being a penalty force of
  // 1e5 N, 23 times a node's submerged weight (4.4 kN, which sinks it by 44 um at rest).
  EXPECT_GT(deepest, -1e-3);
}

}  // namespace
}  // namespace pipelay
