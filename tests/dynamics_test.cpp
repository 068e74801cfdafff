// HHT-alpha time integration (formulation.md §7) through whole dynamic stages, against the
// method's own closed form and against energy conservation.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <memory>

#include "io/scene_reader.h"
#include "model/build_model.h"
#include "stages/stage_runner.h"

namespace pipelay {
namespace {

constexpr double kPi = 3.14159265358979323846;

// An axial bar, 1 m, EA = (2 pi)^2 N, 2 kg/m: a linear oscillator whose free end carries
// m = 1 kg on a spring k = EA/L, period T = 2 pi sqrt(m/k) = 1 s. Stretched 1e-4 m statically, then
// released in a dynamic stage; returns the free end's displacement at every step (and, through
// `velocity`, its velocity).
// `extra`: more keys of the dynamic stage (mass, rayleigh_damping).
std::vector<double> releasedBar(double dt, double alpha, double duration,
                                std::vector<double>* velocity = nullptr,
                                const std::string& extra = "") {
  const std::string text = R"(
sections:
  - {name: s, outer_diameter: 0.1, wall_thickness: 0.01, youngs_modulus: 2.0e11, poisson_ratio: 0.3,
     density: 7850, EA: 39.47841760435743, EI: 100.0, GJ: 100.0, mass_per_length: 2.0}
lines:
  - {name: bar, section: s, start: [0, 0, 0], end: [1, 0, 0], elements: 1}
modules: {beam: {}}
solver: {relative_update_tolerance: 1.0e-13, residual_tolerance: 1.0e-12}
stages:
  - name: stretch
    boundary_conditions:
      - {node: bar.start, fix: all}
      - {node: bar.end, displacement: [1.0e-4, 0, 0], fix: [rx, ry, rz]}
  - name: release
    type: dynamic
    duration: )" + std::to_string(duration) + R"(
    time_step: )" + std::to_string(dt) + R"(
    alpha: )" + std::to_string(alpha) + "\n" + extra + R"(
    boundary_conditions:
      - {node: bar.start, fix: all}
      - {node: bar.end, fix: [y, z, rx, ry, rz]}
)";
  Scene scene = parseScene(text, "bar.yaml");
  scene.stages[1].alpha = alpha;  // exactly, not through its decimal text
  Model model = buildModel(scene);
  Timers timers;
  StageRunner runner(scene, model, timers);
  std::vector<double> history{1e-4};
  if (velocity) *velocity = {0.0};
  RunOptions options;
  options.quiet = true;
  options.onStep = [&](const Configuration& c) {
    if (c.time <= 0) return;
    history.push_back(c.position[1].x() - 1.0);
    if (velocity) velocity->push_back(c.velocity[1][0]);
  };
  runner.run(options);
  return history;
}

// The HHT-alpha amplification of an oscillator (omega dt = W, damping ratio zeta): its principal
// root rho exp(i W_bar) gives the period T_bar = 2 pi dt / W_bar and damping -ln(rho) / W_bar.
std::complex<double> principalRoot(double W, double alpha, double zeta = 0) {
  const double beta = 0.25 * (1 - alpha) * (1 - alpha), gamma = 0.5 - alpha;
  // Unknowns (d, v dt, a dt^2) at n+1 from those at n, with omega = W / dt:
  //  a + (1 + alpha) (2 zeta W v + W^2 d) = alpha (2 zeta W v_n + W^2 d_n)
  //  d - beta a = d_n + v_n + (1/2 - beta) a_n
  //  v - gamma a = v_n + (1 - gamma) a_n
  Eigen::Matrix3d A, B;
  A << (1 + alpha) * W * W, (1 + alpha) * 2 * zeta * W, 1, 1, 0, -beta, 0, 1, -gamma;
  B << alpha * W * W, alpha * 2 * zeta * W, 0, 1, 1, 0.5 - beta, 0, 1, 1 - gamma;
  const Eigen::Vector3cd lambda = (A.inverse() * B).eigenvalues();
  std::complex<double> best = lambda[0];
  for (int i = 1; i < 3; ++i)
    if (std::abs(lambda[i].imag()) > std::abs(best.imag())) best = lambda[i];
  return best;
}

// rho and W_bar of a sampled damped oscillation, from the recurrence
// d_n+1 = 2 rho cos(W_bar) d_n - rho^2 d_n-1 fitted by least squares (after the spurious root died).
std::complex<double> measuredRoot(const std::vector<double>& d) {
  Eigen::MatrixXd X(d.size() - 42, 2);
  Eigen::VectorXd y(d.size() - 42);
  for (size_t n = 41; n + 1 < d.size(); ++n) {
    X(n - 41, 0) = d[n];
    X(n - 41, 1) = d[n - 1];
    y(n - 41) = d[n + 1];
  }
  const Eigen::Vector2d pq = X.colPivHouseholderQr().solve(y);
  const double rho = std::sqrt(-pq[1]);
  return std::polar(rho, std::acos(pq[0] / (2 * rho)));
}

TEST(Dynamics, PeriodAndDampingOfAnOscillatorMatchTheHhtClosedForm) {
  for (double alpha : {0.0, -0.1, -1.0 / 3.0})
    for (double ratio : {0.05, 0.1}) {  // dt / T with T = 1 s
      const std::complex<double> expected = principalRoot(2 * kPi * ratio, alpha);
      const std::complex<double> measured = measuredRoot(releasedBar(ratio, alpha, 20.0));
      const double period = 2 * kPi * ratio / std::arg(measured);
      const double damping = -std::log(std::abs(measured)) / std::arg(measured);
      EXPECT_NEAR(period, 2 * kPi * ratio / std::arg(expected), 1e-6) << alpha << " " << ratio;
      EXPECT_NEAR(damping, -std::log(std::abs(expected)) / std::arg(expected), 1e-6)
          << alpha << " " << ratio;
      if (alpha == 0.0) {
        EXPECT_NEAR(damping, 0.0, 1e-9);  // the trapezoidal rule does not damp
      } else {
        EXPECT_GT(damping, 0.0);  // alpha < 0 only ever damps
      }
    }
}

TEST(Dynamics, ConsistentMassGivesTheOscillatorItsClosedFormPeriod) {
  // One element, the far end free: lumped, it carries m L / 2 = 1 kg (T = 1 s); consistent, its
  // diagonal m L / 3 (the fixed end's coupling does not act): omega^2 = 1.5 (2 pi)^2.
  const double omega = 2 * kPi * std::sqrt(1.5), dt = 0.05;
  const std::complex<double> expected = principalRoot(omega * dt, -0.1);
  const std::complex<double> measured =
      measuredRoot(releasedBar(dt, -0.1, 20.0, nullptr, "    mass: consistent\n"));
  EXPECT_NEAR(std::arg(measured), std::arg(expected), 1e-6 * std::arg(expected));
  EXPECT_NEAR(std::abs(measured), std::abs(expected), 1e-7);
}

TEST(Dynamics, RayleighDampingGivesTheClosedFormDampedRoot) {
  // c = a0 m + a1 k: zeta = a0 / (2 omega) + a1 omega / 2 at omega = 2 pi; the beam's part acts on
  // the bar's stretching rate only (its rigid part, half the end's velocity as a translation, is
  // taken out and K removes it anyway).
  const double a0 = 0.2, a1 = 0.005, omega = 2 * kPi, dt = 0.05;
  const double zeta = a0 / (2 * omega) + a1 * omega / 2;
  for (double alpha : {0.0, -0.1}) {
    const std::complex<double> expected = principalRoot(omega * dt, alpha, zeta);
    const std::complex<double> measured = measuredRoot(
        releasedBar(dt, alpha, 20.0, nullptr, "    rayleigh_damping: [0.2, 0.005]\n"));
    EXPECT_NEAR(std::arg(measured), std::arg(expected), 1e-6 * std::arg(expected)) << alpha;
    EXPECT_NEAR(std::abs(measured), std::abs(expected), 1e-7) << alpha;
    EXPECT_LT(std::abs(measured), std::abs(principalRoot(omega * dt, alpha)));  // it does damp
  }
}

TEST(Dynamics, DisplacementConvergesAtSecondOrderInTheTimeStep) {
  // Against the exact free vibration u0 cos(2 pi t) at t = 1.25 s, where it crosses zero: there the
  // error is the phase error itself (at a peak it would be its square).
  auto error = [](double dt) {
    const std::vector<double> d = releasedBar(dt, -0.1, 1.25);
    return std::abs(d.back());
  };
  const double e1 = error(0.02), e2 = error(0.01), e3 = error(0.005);
  EXPECT_NEAR(std::log2(e1 / e2), 2.0, 0.15);
  EXPECT_NEAR(std::log2(e2 / e3), 2.0, 0.15);
}

}  // namespace
}  // namespace pipelay

#include "beam/corotational_element.h"

namespace pipelay {
namespace {

// Total energy of a free, undamped structure under gravity: kinetic (lumped masses, isotropic
// rotary inertia), gravitational, and the elements' strain energy 1/2 f_l . d_l.
double energy(const Model& model, const Configuration& c, double g) {
  const std::vector<Vector6d> mass = lumpedMass(model);
  double e = 0;
  for (int n = 0; n < model.nodeCount(); ++n) {
    for (int i = 0; i < 6; ++i) e += 0.5 * mass[n][i] * c.velocity[n][i] * c.velocity[n][i];
    e += mass[n][0] * g * c.position[n].z();
  }
  for (const BeamElement& el : model.elements) {
    const PipeSection& s = model.sections[el.section];
    const CorotationalResponse r = evaluateCorotationalElement(
        {c.position[el.node[0]], c.position[el.node[1]], c.rotation[el.node[0]], c.rotation[el.node[1]]},
        el.restLength, {s.EA, s.EI, s.GJ}, false);
    e += 0.5 * r.localForce.dot(r.localDeformation);
  }
  return e;
}

// A 10 m steel pipe pinned at one end, held horizontal, released under gravity: it swings through
// large rotations like a (flexible) pendulum. Returns the energy at every step.
std::vector<double> swingingPipe(double alpha, double dt, double duration) {
  const std::string text = R"(
sections:
  - {name: s, outer_diameter: 0.32385, wall_thickness: 0.0175, youngs_modulus: 207.0e9,
     poisson_ratio: 0.3, density: 7850}
lines:
  - {name: pipe, section: s, start: [0, 0, 0], end: [10, 0, 0], elements: 10}
modules: {beam: {}, gravity: {}}
solver: {relative_update_tolerance: 1.0e-12}
stages:
  - name: hold
    boundary_conditions:
      - {node: pipe.start, fix: [x, y, z, rx]}
      - {node: pipe.end, fix: [x, y, z]}
  - name: swing
    type: dynamic
    duration: )" + std::to_string(duration) + R"(
    time_step: )" + std::to_string(dt) + R"(
    boundary_conditions:
      - {node: pipe.start, fix: [x, y, z, rx]}
)";
  Scene scene = parseScene(text, "pendulum.yaml");
  scene.stages[1].alpha = alpha;
  Model model = buildModel(scene);
  Timers timers;
  StageRunner runner(scene, model, timers);
  std::vector<double> energies;
  RunOptions options;
  options.quiet = true;
  options.onStep = [&](const Configuration& c) {
    if (c.time > 0) energies.push_back(energy(model, c, 9.81));
  };
  runner.run(options);
  return energies;
}

TEST(Dynamics, OscillatorEnergyIsConservedWithoutAlphaAndNeverGrowsWithIt) {
  // The released bar: E = 1/2 k d^2 + 1/2 m v^2, k = (2 pi)^2 N/m, m = 1 kg.
  const double k = 39.47841760435743, m = 1.0;
  for (double alpha : {0.0, -0.1, -1.0 / 3.0}) {
    std::vector<double> v;
    const std::vector<double> d = releasedBar(0.05, alpha, 5.0, &v);
    const double e0 = 0.5 * k * d[0] * d[0];
    for (size_t n = 0; n < d.size(); ++n) {
      const double e = 0.5 * k * d[n] * d[n] + 0.5 * m * v[n] * v[n];
      if (alpha == 0.0) {
        EXPECT_NEAR(e, e0, 1e-9 * e0) << "step " << n;
      } else {
        EXPECT_LE(e, e0 * (1 + 1e-9)) << "alpha " << alpha << " step " << n;
      }
    }
  }
}

TEST(Dynamics, SwingingPipeConservesEnergyWithoutAlpha) {
  // A physical pendulum of 10 m: period ~ 2 pi sqrt(2L / 3g) = 5.2 s for small swings; released
  // from the horizontal it swings through 90 degrees and back. Three swings at dt = 0.01 s.
  const std::vector<double> e = swingingPipe(0.0, 0.01, 15.0);
  ASSERT_FALSE(e.empty());
  const double scale = 129.687 * 10 * 9.81 * 5;  // m g L/2: the energy the swing exchanges
  double worst = 0;
  for (double v : e) worst = std::max(worst, std::abs(v - e.front()));
  EXPECT_LT(worst, 1e-3 * scale);
}

TEST(Dynamics, SwingingPipeLosesEnergyWithNegativeAlpha) {
  const std::vector<double> e = swingingPipe(-0.1, 0.01, 15.0);
  ASSERT_FALSE(e.empty());
  EXPECT_LT(e.back(), e.front());
}

}  // namespace
}  // namespace pipelay

#include "vessel/vessel_module.h"
#include "waves/waves_module.h"

namespace pipelay {
namespace {

// A scene's sea and vessel, built apart from its run: where the hang-off point independently is.
// Not movable: the vessel keeps the environment, which points at the sea.
class IndependentVessel {
 public:
  explicit IndependentVessel(const Scene& scene) : environment_(scene.environment) {
    for (const auto& [name, parameters] : scene.modules) {
      if (name == "waves") {
        waves_ = std::make_unique<Waves>(parameters, environment_);
        environment_.waves = &waves_->field();
      }
      if (name == "vessel") vessel_ = std::make_unique<Vessel>(parameters, environment_);
    }
  }
  IndependentVessel(const IndependentVessel&) = delete;
  IndependentVessel& operator=(const IndependentVessel&) = delete;
  const Vessel& vessel() const { return *vessel_; }

 private:
  Environment environment_;
  std::unique_ptr<Waves> waves_;
  std::unique_ptr<Vessel> vessel_;
};

TEST(Dynamics, VesselFollowingEndStaysOnTheHangOffPoint) {
  // A short pipe hanging from a box-hull vessel in a regular wave, with drag and added mass: the
  // top node must sit on the hang-off point at every step, and the run must stay finite.
  const std::string text = R"(
sections:
  - {name: s, outer_diameter: 0.32385, wall_thickness: 0.0175, youngs_modulus: 207.0e9,
     poisson_ratio: 0.3, density: 7700}
lines:
  - {name: pipe, section: s, start: [0, 0, -40], end: [0, 0, 5], elements: 9}
environment: {water_depth: 100}
modules:
  beam: {}
  gravity: {}
  buoyancy: {}
  waves: {type: regular, height: 2.0, period: 8.0, direction: 30}
  vessel: {reference: [0, 0, 5], hang_off: [10, 2, 0], length: 120, beam: 25, draught: 7, kg: 8}
  hydrodynamics: {drag_coefficient: 1.2, added_mass_coefficient: 1.0}
stages:
  - name: hang
    load_steps: 2
    boundary_conditions:
      - {node: pipe.end, follow_vessel: true, fix: [rz]}
  - name: heave
    type: dynamic
    duration: 16
    time_step: 0.2
    boundary_conditions:
      - {node: pipe.end, follow_vessel: true, fix: [rz]}
)";
  Scene scene = parseScene(text, "hang.yaml");
  Model model = buildModel(scene);
  Timers timers;
  StageRunner runner(scene, model, timers);
  // The same sea and vessel, built independently, say where the hang-off point is.
  const IndependentVessel independent(scene);
  const Vessel& vessel = independent.vessel();
  int steps = 0;
  double worst = 0;
  bool finite = true;
  RunOptions options;
  options.quiet = true;
  options.onStep = [&](const Configuration& c) {
    if (c.time <= 0) return;
    ++steps;
    for (const Eigen::Vector3d& x : c.position) finite = finite && x.allFinite();
    worst = std::max(worst, (c.position.back() - vessel.hangOff(c.time)).norm());
  };
  runner.run(options);
  EXPECT_EQ(steps, 80);
  EXPECT_TRUE(finite);
  EXPECT_LT(worst, 1e-9);
  // The vessel does move the top: a regular 2 m wave heaves a box hull by a good part of a metre.
  double heave = 0;
  for (double t = 0; t < 16; t += 0.5)
    heave = std::max(heave, std::abs(vessel.hangOff(t).z() - vessel.hangOff(0).z()));
  EXPECT_GT(heave, 0.2);
}

// The bottom end of a pipe hanging from a vessel, after 1 s of heave in a 3 m sea, on `elements`
// elements; `steps`, `iterations`: the dynamic stage's accepted steps and their Newton iterations
// (worst step); `offHangOff`: the top node's worst distance from the hang-off point.
struct HangingRun {
  Eigen::Vector3d hung, bottom;  // the bottom end at rest (after the static stage) and after 1 s
  int steps = 0;
  size_t iterations = 0;
  double offHangOff = 0;
};

HangingRun hangFromVessel(int elements) {
  const std::string text = R"(
sections:
  - {name: s, outer_diameter: 0.32385, wall_thickness: 0.0175, youngs_modulus: 207.0e9,
     poisson_ratio: 0.3, density: 7700}
lines:
  - {name: pipe, section: s, start: [10, 2, -20], end: [10, 2, 0], elements: )" +
                           std::to_string(elements) + R"(}
environment: {water_depth: 100}
modules:
  beam: {}
  gravity: {}
  waves: {type: regular, height: 3.0, period: 7.0, direction: 30, ramp: 2}
  vessel: {reference: [0, 0, 5], hang_off: [10, 2, 0], length: 120, beam: 25, draught: 7, kg: 8}
stages:
  - name: hang
    load_steps: 2
    boundary_conditions: [{node: pipe.end, follow_vessel: true}]
  - name: heave
    type: dynamic
    duration: 1
    time_step: 0.1
    alpha: -0.3
    boundary_conditions: [{node: pipe.end, follow_vessel: true}]
)";
  Scene scene = parseScene(text, "hang.yaml");
  Model model = buildModel(scene);
  Timers timers;
  StageRunner runner(scene, model, timers);
  const IndependentVessel independent(scene);
  const Vessel& vessel = independent.vessel();
  HangingRun run;
  RunOptions options;
  options.quiet = true;
  options.onStep = [&](const Configuration& c) {
    if (c.time <= 0) {
      run.hung = c.position.front();
      return;
    }
    ++run.steps;
    run.offHangOff = std::max(run.offHangOff, (c.position.back() - vessel.hangOff(c.time)).norm());
    run.bottom = c.position.front();
  };
  runner.run(options);
  const std::vector<SolveReport>& reports = runner.solveReports();
  for (size_t k = reports.size() - run.steps; k < reports.size(); ++k)
    run.iterations = std::max(run.iterations, reports[k].iterations.size());
  return run;
}

TEST(Dynamics, AFineMeshFollowsAVesselWithoutCuttingItsSteps) {
  // 2 cm elements (12 EI / L^3 = 6e13 N/m) hanging from a vessel. The step's first iterate must
  // not kink the pipe at the vessel: with the vessel node moved exactly and its neighbour by the
  // Newmark extrapolation (which lags the vessel by O((gamma - 1/2) h^2 a), millimetres in this
  // sea), the first residual was 1e10 N, Newton diverged and the steps were cut back to 0.025 s.
  const HangingRun fine = hangFromVessel(1000);
  EXPECT_EQ(fine.steps, 10);
  EXPECT_LE(fine.iterations, 3u);
  EXPECT_LT(fine.offHangOff, 1e-9);
  // Reference: a 20-element mesh (1 m elements, 1e6 times less stiff against a kink), whose
  // bottom end moves with the fine one's (0.2 mm apart); the sea moved it by 8 cm in the second.
  const HangingRun coarse = hangFromVessel(20);
  EXPECT_EQ(coarse.steps, 10);
  EXPECT_LT((fine.bottom - coarse.bottom).norm(), 1e-3);
  EXPECT_GT((fine.bottom - fine.hung).norm(), 0.05);
}

}  // namespace
}  // namespace pipelay

namespace pipelay {
namespace {

// A state the static solve accepts as equilibrium starts a dynamic stage at rest: M a0 = -F would
// turn its round-off residual into accelerations of the 2.6 kg nodes of 2 cm elements, and the pipe
// would start to move (3-4 iterations per step instead of 1, displacements of micrometres).
TEST(Dynamics, AFineMeshInStaticEquilibriumStaysAtRest) {
  const std::string text = R"(
sections:
  - {name: s, outer_diameter: 0.32385, wall_thickness: 0.0175, youngs_modulus: 207.0e9,
     poisson_ratio: 0.3, density: 7850}
lines:
  - {name: pipe, section: s, start: [0, 0, 0], end: [20, 0, 0], elements: 1000}
modules: {beam: {}, gravity: {}}
stages:
  - name: hang
    load_steps: 2
    boundary_conditions: [{node: pipe.start, fix: all}, {node: pipe.end, fix: [x, y, z]}]
  - name: rest
    type: dynamic
    duration: 0.5
    time_step: 0.05
    alpha: -0.3
    boundary_conditions: [{node: pipe.start, fix: all}, {node: pipe.end, fix: [x, y, z]}]
)";
  const Scene scene = parseScene(text, "rest.yaml");
  const Model model = buildModel(scene);
  Timers timers;
  StageRunner runner(scene, model, timers);
  std::vector<Configuration> states;
  RunOptions options;
  options.quiet = true;
  options.onStep = [&](const Configuration& c) { states.push_back(c); };
  runner.run(options);
  ASSERT_EQ(states.size(), 12u);  // 2 load steps, 10 time steps
  const Configuration& equilibrium = states[1];
  double moved = 0;
  for (size_t k = 2; k < states.size(); ++k)
    for (int n = 0; n < model.nodeCount(); ++n)
      moved = std::max(moved, (states[k].position[n] - equilibrium.position[n]).norm());
  EXPECT_LT(moved, 1e-9);
  const std::vector<SolveReport>& reports = runner.solveReports();
  for (size_t k = 2; k < reports.size(); ++k) EXPECT_LE(reports[k].iterations.size(), 1u);
}

}  // namespace
}  // namespace pipelay
