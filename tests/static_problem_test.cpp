// The assembled problem the solver sees: its Jacobian (beam + gravity + line load + fixed and
// follower nodal loads + prescribed DOF, in the solver's incremental-rotation variables) against a
// central finite difference of its residual, at a deformed large-rotation state; and the same for
// an HHT time step with seabed contact and friction, whose force acts at the step's end.
#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "beam/corotational_beam.h"
#include "buoyancy/buoyancy.h"
#include "gravity/gravity.h"
#include "hydrodynamics/hydrodynamics.h"
#include "line_load/line_load.h"
#include "seabed/seabed.h"
#include "stages/static_problem.h"

namespace pipelay {
namespace {

Eigen::MatrixXd denseJacobian(const BlockGraph& g, const std::vector<double>& values) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6 * g.ownedCount(), 6 * g.overlapCount());
  for (int r = 0; r < g.ownedCount(); ++r)
    for (int k = g.rowStart[r]; k < g.rowStart[r + 1]; ++k)
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b) J(6 * r + a, 6 * g.columns[k] + b) = values[g.valueIndex(r, a, k, b)];
  return J;
}

// The problem's Jacobian at x against central differences of its residual: as a whole, and per
// column, so that a small module's error cannot hide behind the beam's stiffness.
void expectJacobianMatchesDifferences(StaticProblem& problem, const BlockGraph& graph,
                                      const std::vector<double>& x) {
  const int n = static_cast<int>(x.size());
  std::vector<double> residual(n), values(36 * graph.blockCount());
  ASSERT_TRUE(problem.evaluate(x.data(), residual.data(), values.data()));
  const Eigen::MatrixXd J = denseJacobian(graph, values);
  Eigen::MatrixXd fd(n, n);
  const double h = 1e-6;
  std::vector<double> plus(n), minus(n);
  for (int j = 0; j < n; ++j) {
    std::vector<double> xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    ASSERT_TRUE(problem.evaluate(xp.data(), plus.data(), nullptr));
    ASSERT_TRUE(problem.evaluate(xm.data(), minus.data(), nullptr));
    for (int i = 0; i < n; ++i) fd(i, j) = (plus[i] - minus[i]) / (2 * h);
  }
  EXPECT_LT((fd - J).norm() / J.norm(), 1e-6);
  for (int j = 0; j < n; ++j)
    EXPECT_LT((fd.col(j) - J.col(j)).norm(), 1e-6 * J.col(j).norm() + 1e-3) << "column " << j;
}

// The paper's pipe (Table 4), steel of 7850 kg/m^3.
PipeSection paperPipe() {
  PipeSection section;
  section.outerDiameter = 0.32385;
  section.wallThickness = 0.0175;
  section.youngsModulus = 207e9;
  section.poissonRatio = 0.3;
  section.density = 7850;
  section.deriveStiffness();
  return section;
}

// 12 m of that pipe in unequal elements, pressed 2 cm into a seabed 50 m down (penalty 1e6 N/m,
// friction 0.3 axial, 0.5 lateral, fully mobilised after 20 mm), with the beam and gravity. Built in
// place: the seabed module keeps references to the model and the environment.
struct PipeOnSeabed {
  Model model;
  Environment environment;
  std::vector<std::unique_ptr<PhysicsModule>> modules;
  explicit PipeOnSeabed(const std::vector<double>& elementLengths = {3.0, 4.0, 2.0, 3.0}) {
    double length = 0;
    for (double l : elementLengths) length += l;
    model.sections.push_back(paperPipe());
    model.addStraightLine("pipe", 0, Eigen::Vector3d(0, 0, -49.86),
                          Eigen::Vector3d(length, 0, -49.86), elementLengths);
    environment.waterDepth = 50;
    ModuleParameters seabed;
    seabed.set("penalty", 1.0e6);
    seabed.set("axial_friction", 0.3);
    seabed.set("lateral_friction", 0.5);
    seabed.set("mobilisation_distance", 0.02);
    modules.push_back(std::make_unique<CorotationalBeam>());
    modules.push_back(std::make_unique<Gravity>());
    modules.push_back(std::make_unique<Seabed>(seabed, model, environment));
  }
  // Adds the water's modules: buoyancy, and Morison's drag (normal and tangential, in a current)
  // with added mass, whose per-thread scratch and per-node masses the two threads share.
  void addWater() {
    ModuleParameters buoyancy;
    buoyancy.set("moments", true);
    buoyancy.set("area_mismatch", true);
    buoyancy.set("capped_ends", false);
    buoyancy.set("model", std::string("pressure"));
    modules.push_back(std::make_unique<Buoyancy>(buoyancy, model));
    ModuleParameters morison;
    morison.set("drag_coefficient", 1.0);
    morison.set("added_mass_coefficient", 1.0);
    morison.set("tangential_drag_coefficient", 0.5);
    morison.set("current_speed", 0.8);
    morison.set("current_direction", 30.0);
    modules.push_back(std::make_unique<Hydrodynamics>(morison, model));
  }
  PipeOnSeabed(const PipeOnSeabed&) = delete;
  PipeOnSeabed& operator=(const PipeOnSeabed&) = delete;
};

TEST(StaticProblem, JacobianMatchesCentralDifferenceOfResidual) {
  Model model;
  model.sections.push_back(paperPipe());
  // 13 m long, in unequal elements.
  model.addStraightLine("pipe", 0, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(12, 3, -4),
                        {3.0, 4.0, 2.0, 4.0});

  std::vector<std::unique_ptr<PhysicsModule>> modules;
  modules.push_back(std::make_unique<CorotationalBeam>());
  modules.push_back(std::make_unique<Gravity>());
  ModuleParameters lineLoad;
  lineLoad.set("q", Eigen::Vector3d(200, -100, 50));
  modules.push_back(std::make_unique<LineLoad>(lineLoad, model));

  const DofMap map = DofMap::build(model, 0, 1);
  Timers timers;
  const Environment environment;
  StaticProblem problem(model, environment, modules, map, timers);

  // A deformed start: nodes moved and turned by random amounts.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  Configuration start = Configuration::reference(model);
  for (int n = 0; n < model.nodeCount(); ++n) {
    start.position[n] += 0.2 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    start.rotation[n] = rotationQuaternion(0.2 * Eigen::Vector3d(u(rng), u(rng), u(rng))) *
                        start.rotation[n];
  }
  NodalConstraint clamp;
  clamp.node = 0;
  clamp.prescribed.fill(true);
  clamp.increment << 0.01, 0, -0.02, 0.05, 0, 0.1;
  NodalLoad fixed{2, Eigen::Vector3d(1e4, 2e4, -3e4), Eigen::Vector3d(5e3, 0, 1e3), false};
  NodalLoad follower{4, Eigen::Vector3d(-2e4, 1e4, 4e4), Eigen::Vector3d(1e4, -2e4, 3e3), true};
  problem.setStep(start, 0.7, {clamp}, {fixed, follower});

  // An iterate with large incremental rotations (up to ~0.6 rad).
  const int n = 6 * model.nodeCount();
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = (i % 6 < 3 ? 0.05 : 0.35) * u(rng);

  expectJacobianMatchesDifferences(problem, map.graph, x);
}

// A time step (alpha = -0.3) of a pipe pressed into the seabed at some nodes, sliding against
// friction at others: the HHT residual with the contact force at the step's end, M a_n+1 and the
// velocity-dependent terms through Newmark's rates; with a lumped and a consistent mass (whose
// couplings between neighbours join the Jacobian), and with mass-proportional Rayleigh damping.
class TimeStepJacobian : public ::testing::TestWithParam<std::tuple<bool, double>> {};

TEST_P(TimeStepJacobian, WithSeabedContactMatchesCentralDifference) {
  const auto [consistentMass, massDamping] = GetParam();
  const PipeOnSeabed scene;
  const Model& model = scene.model;
  const Environment& environment = scene.environment;
  const auto& modules = scene.modules;
  ASSERT_TRUE(modules.back()->actsAtStepEnd());

  const DofMap map = DofMap::build(model, 0, 1);
  Timers timers;
  StaticProblem problem(model, environment, modules, map, timers);
  problem.setDynamics(consistentMass, massDamping, 0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  TimeStep step;
  step.dt = 0.05;
  step.alpha = -0.3;
  step.time = 0.05;
  for (int i = 0; i < 6 * model.nodeCount(); ++i) step.previousForce.push_back(1e3 * u(rng));
  problem.setTimeStep(&step);
  Configuration start = Configuration::reference(model);
  for (int n = 0; n < model.nodeCount(); ++n) {
    start.position[n] += Eigen::Vector3d(0.02 * u(rng), 0.02 * u(rng), 0.05 * u(rng));
    start.velocity[n] << 0.3 * u(rng), 0.3 * u(rng), 0.1 * u(rng), 0.1 * u(rng), 0, 0;
    start.acceleration[n] << u(rng), u(rng), u(rng), 0, 0.2 * u(rng), 0;
  }
  problem.setStep(start, 1.0, {}, {});

  // Small increments (within the friction's mobilisation distance): smooth around the iterate.
  const int n = 6 * model.nodeCount();
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = (i % 6 < 3 ? 0.004 : 0.01) * u(rng);
  expectJacobianMatchesDifferences(problem, map.graph, x);
}

INSTANTIATE_TEST_SUITE_P(StaticProblem, TimeStepJacobian,
                         ::testing::Values(std::make_tuple(false, 0.0), std::make_tuple(true, 0.0),
                                           std::make_tuple(true, 0.3)));

// Two threads: the same residual and Jacobian as one, bit for bit, in a time step with the beam,
// gravity and the seabed (with its step-end part), each thread evaluating all of them on half of
// the nodes; and an element that leaves its range (the beam throws std::domain_error, on either
// thread) makes the iterate unusable on both, after which the next evaluation works.
// Bit for bit, also with more elements than an ElementSums chunk holds: 40 elements are summed in
// chunks of 16, 16 and 8 on one thread, and of 16 and 4 on each of two.
class TwoThreads : public ::testing::TestWithParam<int> {};

TEST_P(TwoThreads, EvaluateLikeOneAndReportAnUnusableIterate) {
  PipeOnSeabed scene(GetParam() == 4 ? std::vector<double>{3.0, 4.0, 2.0, 3.0}
                                      : std::vector<double>(GetParam(), 0.3));
  if (GetParam() > 4) scene.addWater();
  const Model& model = scene.model;
  const Environment& environment = scene.environment;
  const auto& modules = scene.modules;
  const DofMap map = DofMap::build(model, 0, 1);
  Timers timers;
  StaticProblem one(model, environment, modules, map, timers, 1);
  StaticProblem two(model, environment, modules, map, timers, 2);
  TimeStep step;
  step.dt = 0.05;
  step.alpha = -0.3;
  step.time = 0.05;
  step.previousForce.assign(6 * model.nodeCount(), 100.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Configuration start = Configuration::reference(model);
  for (int n = 0; n < model.nodeCount(); ++n) start.position[n].z() += 0.05 * u(rng);
  for (StaticProblem* p : {&one, &two}) {
    p->setDynamics(false, 0, 0);
    p->setTimeStep(&step);
    p->setStep(start, 1.0, {}, {});
  }
  const int n = 6 * model.nodeCount(), values = 36 * map.graph.blockCount();
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = 0.01 * u(rng);
  std::vector<double> r1(n), r2(n), J1(values), J2(values);
  for (int k = 0; k < 50; ++k) {  // again and again: the worker takes some, the owner others
    ASSERT_TRUE(one.evaluate(x.data(), r1.data(), J1.data()));
    ASSERT_TRUE(two.evaluate(x.data(), r2.data(), J2.data()));
    ASSERT_EQ(r1, r2) << "evaluation " << k;
    ASSERT_EQ(J1, J2) << "evaluation " << k;
    // The force scale too: summed row by row, whichever thread gathered a row.
    ASSERT_EQ(one.residualScale().forceSquared, two.residualScale().forceSquared);
    ASSERT_EQ(one.residualScale().roundOffSquared, two.residualScale().roundOffSquared);
    ASSERT_TRUE(two.evaluate(x.data(), r2.data(), nullptr));
    ASSERT_EQ(r1, r2) << "residual-only evaluation " << k;
  }
  // Node 1 (the caller's half), then the last node (the worker's), that far away: the element's
  // geometry overflows.
  for (const int node : {1, model.nodeCount() - 1}) {
    std::vector<double> far = x;
    far[6 * node] = 1e300;
    EXPECT_FALSE(one.evaluate(far.data(), r1.data(), J1.data())) << "node " << node;
    EXPECT_FALSE(two.evaluate(far.data(), r2.data(), J2.data())) << "node " << node;
    ASSERT_TRUE(two.evaluate(x.data(), r2.data(), J2.data()));
    ASSERT_TRUE(one.evaluate(x.data(), r1.data(), J1.data()));
    EXPECT_EQ(r1, r2);
  }
}

INSTANTIATE_TEST_SUITE_P(StaticProblem, TwoThreads, ::testing::Values(4, 40));

// A converged increment that has not made a support's prescribed displacement is refused: the
// residual's prescribed rows (metres) hide under a limit in newtons.
TEST(StaticProblem, AnIncrementThatMissesAPrescribedDisplacementIsRefused) {
  const PipeOnSeabed scene;
  const DofMap map = DofMap::build(scene.model, 0, 1);
  Timers timers;
  StaticProblem problem(scene.model, scene.environment, scene.modules, map, timers, 1);
  NodalConstraint lift;
  lift.node = scene.model.nodeCount() - 1;
  lift.prescribed = {true, true, true, false, false, false};
  lift.increment << 0, 0, 0.375, 0, 0, 0;
  problem.setStep(Configuration::reference(scene.model), 1.0, {lift}, {});
  std::vector<double> increment(6 * scene.model.nodeCount(), 0.0);
  increment[6 * lift.node + 2] = 0.375 * (1 + 1e-12);  // met, to round-off
  EXPECT_EQ(problem.missedPrescribed(increment), "");
  increment[6 * lift.node + 2] = 0.375 * 1e-3;  // a line search's first sliver
  const std::string reason = problem.missedPrescribed(increment);
  EXPECT_NE(reason.find("node " + std::to_string(lift.node) + " DOF 2"), std::string::npos) << reason;
  increment[6 * lift.node + 2] = 0.375;
  increment[6 * lift.node] = 1e-6;  // a fixed DOF moved
  EXPECT_NE(problem.missedPrescribed(increment), "");
}

}  // namespace
}  // namespace pipelay
