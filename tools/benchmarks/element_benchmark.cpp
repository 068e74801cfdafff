// Cost of the corotational beam element and of the work it feeds, on one rank:
//  (a) elementCall: one element evaluation, fast (analytic) and reference (automatic
//      differentiation), with and without the tangent, cycling over 64 random large-rotation states;
//      elementBatchCall: the same states eight at a time (evaluateCorotationalElements, what the
//      beam module calls), the time per element in items_per_second;
//  (b) assembly: one StaticProblem::evaluate (residual + Jacobian of the beam and gravity modules,
//      constraints applied) for chains of 20, 10^4 and 10^5 elements; elementLoop: only the element
//      calls of that assembly, fast and reference, i.e. what the assembly cost before and after;
//  (c) newtonIteration: NewtonSolver iterations (assembly + linear solve + NOX bookkeeping) for the
//      same chains, with linearSolver "default" and "banded". As in solver_benchmark.cpp, one
//      benchmark iteration is a solve() from the step's start capped at kNewton Newton iterations
//      (tolerances 0, never converged), after one untimed solve that sets the solver up;
//      "s_per_newton" is the time per Newton iteration and "evaluate_s_per_newton" /
//      "linear_s_per_newton" its split (the latter: the linear solver alone, factorisation +
//      solve); "first_solve_s" the whole first solve (one-time set-up included) and
//      "residual_reduction" |F| after the kNewton iterations over |F| before them;
//  (d) linearSolve: the "banded" linear solver alone on the Jacobian at the start of the same
//      chains, one factorisation + solve per benchmark iteration (after an untimed one that sets
//      it up), with Method "auto" (block-tridiagonal LU, as NewtonSolver uses it) and "band"
//      (LAPACK band LU, the fallback and the previous solver);
//  (e) buoyancyCall, morisonCall: one elementBuoyancy / elementMorison (the J-lay's pipe and
//      coefficients), with and without the tangent, on an element fully under water and on one
//      crossing the surface, cycling over 64 random states of each; morisonResidualCall: what the
//      hydrodynamics module calls, one element at a time and eight at once;
//  (f) seaCall: the J-lay's sea (Pierson-Moskowitz, Hs 3 m, Tz 7 s, 100 components) at one point,
//      what each time step's start costs per node (the water's motion with its gradients and the
//      surface over it, WaveField::kinematicsBelowSurface) and per element (the surface alone),
//      cycling over 64 points of the J-lay's water column.
//
// The chain is a riser: a vertical steel pipe (Table 4's section, 1 m elements) hanging from a
// clamped top under its own weight, started from a gently wavy shape (all local rotations nonzero)
// so that Newton has something to do and every element is off its rest state, each element
// stretched by the tension it carries. Hanging, the pipe is in tension along its axis, so Newton
// converges at any length: every timed iteration is one of a real solve.
#include <benchmark/benchmark.h>

#include <Thyra_LinearOpWithSolveFactoryHelpers.hpp>
#include <Thyra_TpetraThyraWrappers.hpp>
#include <Tpetra_CrsMatrix.hpp>

#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "assembly/dof_map.h"
#include "beam/corotational_beam.h"
#include "beam/corotational_element.h"
#include "beam/corotational_element_reference.h"
#include "buoyancy/buoyancy.h"
#include "gravity/gravity.h"
#include "hydrodynamics/morison.h"
#include "model/configuration.h"
#include "waves/wave_field.h"
#include "model/model.h"
#include "solver/banded_solver.h"
#include "solver/jacobian_structure.h"
#include "solver/nox_solver.h"
#include "solver/parallel.h"
#include "stages/static_problem.h"
#include "timing/timers.h"

namespace {

using pipelay::CorotationalResponse;
using pipelay::ElementNodes;

constexpr int kNewton = 4;
const long long kChainLengths[] = {20, 10000, 100000};
const char* const kSolvers[] = {"default", "banded"};

using ElementFunction = CorotationalResponse (*)(const ElementNodes&, double,
                                                 const pipelay::BeamStiffness&, bool);
const ElementFunction kImplementations[] = {pipelay::evaluateCorotationalElement,
                                            pipelay::evaluateCorotationalElementReference};
const char* const kImplementationNames[] = {"fast", "reference"};

pipelay::PipeSection steelPipe() {
  pipelay::PipeSection s;  // formulation.md Table 4
  s.name = "steel";
  s.outerDiameter = 0.32385;
  s.wallThickness = 0.0175;
  s.youngsModulus = 207e9;
  s.poissonRatio = 0.3;
  s.density = 7700;
  s.deriveStiffness();
  return s;
}

// ---------------------------------------------------------------------------------------------
// (a) One element call.

// Element frames at arbitrary large rotations, end rotations up to 0.5 rad from them, chords
// stretched by up to 1 %, random quaternion signs (as in corotational_element_test.cpp).
std::vector<ElementNodes> randomElementStates(double L0) {
  std::mt19937 rng(17);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto spin = [&](double maxAngle) {
    return pipelay::rotationQuaternion(
        Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized() * maxAngle *
        (0.5 * (unit(rng) + 1)));
  };
  std::vector<ElementNodes> states(64);
  for (ElementNodes& s : states) {
    const Eigen::Quaterniond frame =
        Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
    s.x1 = 50.0 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    s.x2 = s.x1 + frame * (spin(0.1) * Eigen::Vector3d(L0 * (1 + 0.01 * unit(rng)), 0, 0));
    s.q1 = frame * spin(0.5);
    s.q2 = frame * spin(0.5);
    if (unit(rng) < 0) s.q2.coeffs() *= -1;
  }
  return states;
}

void elementCall(benchmark::State& state) {
  const ElementFunction evaluate = kImplementations[state.range(0)];
  const bool tangent = state.range(1) != 0;
  const pipelay::PipeSection pipe = steelPipe();
  const pipelay::BeamStiffness k{pipe.EA, pipe.EI, pipe.GJ};
  const double L0 = 5.0;
  const std::vector<ElementNodes> states = randomElementStates(L0);
  size_t i = 0;
  for (auto _ : state) {
    CorotationalResponse r = evaluate(states[i++ % states.size()], L0, k, tangent);
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel(std::string(kImplementationNames[state.range(0)]) +
                 (tangent ? ", residual + tangent" : ", residual only"));
}

// Eight elements in one call (evaluateCorotationalElements); the time is per element.
void elementBatchCall(benchmark::State& state) {
  const bool tangent = state.range(0) != 0;
  const pipelay::PipeSection pipe = steelPipe();
  const pipelay::BeamStiffness k[pipelay::kElementLanes] = {
      {pipe.EA, pipe.EI, pipe.GJ}, {pipe.EA, pipe.EI, pipe.GJ}, {pipe.EA, pipe.EI, pipe.GJ},
      {pipe.EA, pipe.EI, pipe.GJ}, {pipe.EA, pipe.EI, pipe.GJ}, {pipe.EA, pipe.EI, pipe.GJ},
      {pipe.EA, pipe.EI, pipe.GJ}, {pipe.EA, pipe.EI, pipe.GJ}};
  const double L0[pipelay::kElementLanes] = {5, 5, 5, 5, 5, 5, 5, 5};
  const std::vector<ElementNodes> states = randomElementStates(5.0);
  CorotationalResponse r[pipelay::kElementLanes];
  size_t i = 0;
  for (auto _ : state) {
    pipelay::evaluateCorotationalElements(pipelay::kElementLanes, &states[i], L0, k, tangent, r);
    benchmark::DoNotOptimize(r);
    i = (i + pipelay::kElementLanes) % states.size();
  }
  state.SetItemsProcessed(state.iterations() * pipelay::kElementLanes);
  state.SetLabel(tangent ? "8 at once, residual + tangent" : "8 at once, residual only");
}

// ---------------------------------------------------------------------------------------------
// (b), (c) The project's real assembly and solver on a hanging pipe.

class HangingPipe {
 public:
  explicit HangingPipe(long long elements) {
    model_.sections.push_back(steelPipe());
    const double L0 = 1.0;
    model_.addStraightLine("riser", 0, Eigen::Vector3d::Zero(),
                           Eigen::Vector3d(0, 0, -L0 * static_cast<double>(elements)),
                           std::vector<double>(elements, L0));
    modules_.push_back(std::make_unique<pipelay::CorotationalBeam>());
    modules_.push_back(std::make_unique<pipelay::Gravity>());
    map_ = pipelay::DofMap::build(model_, pipelay::mpiRank(), pipelay::mpiSize());
    problem_ = std::make_unique<pipelay::StaticProblem>(model_, environment_, modules_, map_,
                                                        timers_);

    // Start: lateral waves in x and y (wavelengths 60 m and 85 m, amplitudes 15 mm and 10 mm)
    // with the triads turned to follow the slope, and a slow twist. Every element's chord has the
    // length it has hanging straight under its own weight (element e holds the nodal loads below
    // it, w L0 (N - e - 1/2), and stretches by that over EA): the waves take their lateral
    // excursion out of the vertical, not out of the element lengths. So Newton starts near
    // equilibrium with the tension in the tangent, and converges at every length (4.6e6 -> 11 N
    // in four iterations at 10^5 elements). The earlier start (waves ten times higher on the
    // unstretched vertical, triads turned the wrong way about x) made Newton diverge from 10^4
    // elements on (|F| 5e8 -> 4e13 in four iterations): the benchmark then timed linear solves of
    // meaningless, wildly ill-conditioned iterates, displacements up to 1e10 m.)
    pipelay::Configuration start = pipelay::Configuration::reference(model_);
    const pipelay::PipeSection& pipe = model_.sections[0];
    const double w = pipe.totalMassPerLength() * environment_.gravity;
    const double kx = 2 * M_PI / 60, ky = 2 * M_PI / 85;
    Eigen::Vector3d previous = Eigen::Vector3d::Zero();
    for (int n = 0; n < model_.nodeCount(); ++n) {
      const double s = static_cast<double>(n) * L0;
      Eigen::Vector3d p(0.015 * std::sin(kx * s), 0.01 * std::sin(ky * s), 0);
      if (n > 0) {
        const double tension = w * L0 * (static_cast<double>(elements - n) + 0.5);
        const double chord = L0 * (1 + tension / pipe.EA);
        const Eigen::Vector2d lateral = p.head<2>() - previous.head<2>();
        p.z() = previous.z() - std::sqrt(chord * chord - lateral.squaredNorm());
      }
      start.position[n] = p;
      previous = p;
      const Eigen::Vector3d slope(0.015 * kx * std::cos(kx * s), 0.01 * ky * std::cos(ky * s), 0);
      // The axis runs along -z: a slope in x turns it about -y, a slope in y about +x.
      const Eigen::Vector3d turn(slope.y(), -slope.x(), 0.002 * std::sin(0.01 * s));
      start.rotation[n] = pipelay::rotationQuaternion(turn) * start.rotation[n];
    }
    pipelay::NodalConstraint top;
    top.node = 0;
    top.prescribed.fill(true);
    problem_->setStep(start, 1.0, {top}, {});
  }

  pipelay::StaticProblem& problem() { return *problem_; }
  const pipelay::BlockGraph& graph() const { return map_.graph; }
  const pipelay::Model& model() const { return model_; }

 private:
  pipelay::Model model_;
  pipelay::Environment environment_;
  std::vector<std::unique_ptr<pipelay::PhysicsModule>> modules_;
  pipelay::DofMap map_;
  pipelay::Timers timers_;
  std::unique_ptr<pipelay::StaticProblem> problem_;
};

// Time per iteration divided by the element count (printed with an SI prefix: "1.2us").
benchmark::Counter perElement(const HangingPipe& pipe) {
  return benchmark::Counter(pipe.model().elementCount(),
                            benchmark::Counter::kIsIterationInvariantRate |
                                benchmark::Counter::kInvert);
}

std::string chainLabel(const HangingPipe& pipe) {
  return std::to_string(pipe.model().elementCount()) + " elements, " +
         std::to_string(6 * pipe.model().nodeCount()) + " DOF";
}

void assembly(benchmark::State& state) {
  HangingPipe pipe(state.range(0));
  const pipelay::BlockGraph& g = pipe.graph();
  // A small increment everywhere, so that every node is away from the step's start.
  std::vector<double> x(6 * g.overlapCount());
  for (size_t i = 0; i < x.size(); ++i) x[i] = 1e-4 * std::sin(0.37 * static_cast<double>(i));
  std::vector<double> residual(6 * g.ownedCount()), jacobian(36 * g.blockCount());
  for (auto _ : state) {
    if (!pipe.problem().evaluate(x.data(), residual.data(), jacobian.data())) {
      state.SkipWithError("StaticProblem::evaluate failed");
      break;
    }
    benchmark::DoNotOptimize(residual.data());
    benchmark::DoNotOptimize(jacobian.data());
  }
  state.SetLabel(chainLabel(pipe));
  state.counters["s_per_element"] = perElement(pipe);
}

// The beam module's element calls of one assembly, alone (fast or reference implementation).
void elementLoop(benchmark::State& state) {
  HangingPipe pipe(state.range(0));
  const ElementFunction evaluate = kImplementations[state.range(1)];
  const pipelay::Model& model = pipe.model();
  // The step's start configuration: the wavy riser.
  const pipelay::Configuration c =
      pipe.problem().applyIncrement(std::vector<double>(6 * model.nodeCount(), 0.0));
  const pipelay::PipeSection& section = model.sections[0];
  const pipelay::BeamStiffness k{section.EA, section.EI, section.GJ};
  for (auto _ : state)
    for (const pipelay::BeamElement& e : model.elements) {
      const ElementNodes nodes{c.position[e.node[0]], c.position[e.node[1]], c.rotation[e.node[0]],
                               c.rotation[e.node[1]]};
      CorotationalResponse r = evaluate(nodes, e.restLength, k, true);
      benchmark::DoNotOptimize(r);
    }
  state.SetLabel(std::string(kImplementationNames[state.range(1)]) + ", " + chainLabel(pipe));
  state.counters["s_per_element"] = perElement(pipe);
}

void newtonIteration(benchmark::State& state) {
  HangingPipe pipe(state.range(0));
  const std::string name = kSolvers[state.range(1)];
  pipelay::NewtonSettings settings;
  settings.linearSolver = name;
  settings.maxIterations = kNewton;
  settings.relativeUpdateTolerance = 0;
  settings.residualTolerance = 0;
  settings.lineSearchFallback = false;
  pipelay::NewtonSolver solver(pipe.problem(), settings);
  // One untimed solve first. The first solve of a NewtonSolver also sets up its linear solver's
  // structures (sparsity analysis, factor storage: at 10^5 elements 80 MB of fresh pages for the
  // block LU, 340 MB for the band LU, which on this VM cost microseconds each to fault in), once
  // per solver; a stage pays that once and then every iteration pays the steady-state cost timed
  // below. With only one timed solve of kNewton iterations at 10^5 elements, the one-time cost used
  // to dominate the per-iteration figures. It is reported separately as first_solve_s (the whole
  // first solve).
  const auto firstStart = std::chrono::steady_clock::now();
  {
    std::vector<double> x = pipe.problem().initialIncrement(nullptr);
    solver.solve(x);
  }
  const double firstSolve =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - firstStart).count();
  double evaluate = 0, linear = 0, reduction = 0;
  for (auto _ : state) {
    std::vector<double> x = pipe.problem().initialIncrement(nullptr);
    const pipelay::SolveReport report = solver.solve(x);
    // A failed evaluate would end the solve early and make the iteration look cheap.
    if (report.iterations.size() != static_cast<size_t>(kNewton)) {
      state.SkipWithError(("Newton stopped early: " + report.failure).c_str());
      break;
    }
    evaluate += report.evaluateSeconds;
    linear += report.linearSolveSeconds;
    reduction = report.iterations.back().residualNorm / report.initialResidualNorm;
    benchmark::DoNotOptimize(x.data());
  }
  state.SetLabel(name + " (" + solver.linearSolverName() + "), " + chainLabel(pipe));
  state.counters["s_per_newton"] = benchmark::Counter(
      kNewton, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  const double n = static_cast<double>(state.iterations()) * kNewton;
  state.counters["evaluate_s_per_newton"] = evaluate / n;
  state.counters["linear_s_per_newton"] = linear / n;
  state.counters["first_solve_s"] = firstSolve;
  // |F| after the kNewton iterations over |F| at the start: that Newton converges, i.e. that the
  // iterations timed are those of a real solve (they diverged at 10^4 elements and more before).
  state.counters["residual_reduction"] = reduction;
}

void linearSolve(benchmark::State& state) {
  using Matrix = Tpetra::CrsMatrix<double>;
  using Node = Matrix::node_type;
  HangingPipe pipe(state.range(0));
  const pipelay::BlockGraph& g = pipe.graph();
  const pipelay::solver_detail::JacobianStructure structure =
      pipelay::solver_detail::buildJacobianStructure(g);
  auto A = Teuchos::rcp(new Matrix(structure.graph));
  std::vector<double> x = pipe.problem().initialIncrement(nullptr);
  std::vector<double> residual(6 * g.ownedCount());
  A->resumeFill();
  if (!pipe.problem().evaluate(x.data(), residual.data(), A->getLocalMatrixHost().values.data())) {
    state.SkipWithError("StaticProblem::evaluate failed");
    return;
  }
  A->fillComplete();
  auto space = Thyra::createVectorSpace<double, int, long long, Node>(structure.rowMap);
  const Teuchos::RCP<const Thyra::LinearOpBase<double>> op =
      Thyra::tpetraLinearOp<double, int, long long, Node>(space, space, A);
  auto b = Thyra::createMember(space), dx = Thyra::createMember(space);
  {
    auto t = Thyra::TpetraOperatorVectorExtraction<double, int, long long, Node>::getTpetraVector(b);
    auto v = t->getLocalViewHost(Tpetra::Access::OverwriteAll);
    for (size_t i = 0; i < residual.size(); ++i) v(i, 0) = -residual[i];
  }
  const auto factory = pipelay::solver_detail::makeBandedLowsFactory();
  auto parameters = Teuchos::rcp(new Teuchos::ParameterList);
  parameters->set("Method", state.range(1) == 0 ? "auto" : "band");
  factory->setParameterList(parameters);
  const auto lows = factory->createOp();
  Thyra::initializeOp<double>(*factory, op, lows.ptr());  // one-time set-up, untimed
  for (auto _ : state) {
    Thyra::initializeOp<double>(*factory, op, lows.ptr());
    Thyra::solve<double>(*lows, Thyra::NOTRANS, *b, dx.ptr());
  }
  state.SetLabel(lows->description() + ", " + chainLabel(pipe));
}

// ---------------------------------------------------------------------------------------------
// (e) One buoyancy / Morison element call.

// A 10 m element of a gently curved pipe (nodal axes up to 0.05 rad off the chord), with moving
// nodes in a moving sea (wave kinematics and their gradients of the order of a 3 m sea). Wet: both
// nodes 20-40 m deep; crossing: node 1 wet, node 2 dry, or the other way round.
struct HydroElement {
  Eigen::Vector3d x1, x2, axis1, axis2, v1, v2;
  pipelay::WaterKinematics water1, water2;
};

std::vector<HydroElement> randomHydroElements(bool crossing) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto vector = [&](double scale) {
    return Eigen::Vector3d(scale * unit(rng), scale * unit(rng), scale * unit(rng));
  };
  const auto matrix = [&](double scale) {
    Eigen::Matrix3d m;
    for (int j = 0; j < 3; ++j) m.col(j) = vector(scale);
    return m;
  };
  const auto water = [&] {
    pipelay::WaterKinematics w;
    w.velocity = vector(1.0);
    w.acceleration = vector(0.8);
    w.velocityGradient = matrix(0.1);
    w.accelerationGradient = matrix(0.1);
    return w;
  };
  std::vector<HydroElement> states(64);
  for (size_t i = 0; i < states.size(); ++i) {
    HydroElement& s = states[i];
    s.x1 = Eigen::Vector3d(100 * unit(rng), 5 * unit(rng), crossing ? -2.5 : -30 + 10 * unit(rng));
    const Eigen::Vector3d chord = Eigen::Vector3d(8, unit(rng), crossing ? 4 : 3 * unit(rng));
    s.x2 = s.x1 + 10 * chord.normalized();
    if (crossing && i % 2) std::swap(s.x1, s.x2);
    const Eigen::Vector3d e1 = (s.x2 - s.x1).normalized();
    s.axis1 = pipelay::rotationMatrix(vector(0.05)) * e1;
    s.axis2 = pipelay::rotationMatrix(vector(0.05)) * e1;
    s.v1 = vector(0.5);
    s.v2 = vector(0.5);
    s.water1 = water();
    s.water2 = water();
  }
  return states;
}

const char* hydroLabel(bool crossing, bool tangent) {
  if (crossing) return tangent ? "crossing the surface, residual + tangent"
                               : "crossing the surface, residual only";
  return tangent ? "under water, residual + tangent" : "under water, residual only";
}

void buoyancyCall(benchmark::State& state) {
  const bool crossing = state.range(0) != 0, tangent = state.range(1) != 0;
  const pipelay::PipeSection pipe = steelPipe();
  const double qb = pipe.outerArea() * 1025 * 9.81;  // empty pipe
  const pipelay::BuoyancyOptions options;
  const std::vector<HydroElement> states = randomHydroElements(crossing);
  pipelay::Matrix12d dF;
  size_t i = 0;
  for (auto _ : state) {
    const HydroElement& s = states[i++ % states.size()];
    pipelay::Vector12d F = pipelay::elementBuoyancy(s.x1, s.x2, s.axis1, s.axis2, qb, 0.0, false,
                                                    false, options, tangent ? &dF : nullptr);
    benchmark::DoNotOptimize(F);
    benchmark::DoNotOptimize(dF);
  }
  state.SetLabel(hydroLabel(crossing, tangent));
}

void morisonCall(benchmark::State& state) {
  const bool crossing = state.range(0) != 0, tangent = state.range(1) != 0;
  pipelay::MorisonCoefficients c;  // the J-lay's: C_d = 1, C_a = 1, no skin friction
  c.diameter = steelPipe().outerDiameter;
  const std::vector<HydroElement> states = randomHydroElements(crossing);
  pipelay::Matrix12d dFdx, dFdv;
  size_t i = 0;
  for (auto _ : state) {
    const HydroElement& s = states[i++ % states.size()];
    pipelay::Vector12d F =
        pipelay::elementMorison(s.x1, s.x2, s.v1, s.v2, s.water1, s.water2, c, 0.0,
                                tangent ? &dFdx : nullptr, tangent ? &dFdv : nullptr);
    benchmark::DoNotOptimize(F);
    benchmark::DoNotOptimize(dFdx);
    benchmark::DoNotOptimize(dFdv);
  }
  state.SetLabel(hydroLabel(crossing, tangent));
}

// What the hydrodynamics module calls: the residual with K = -(dF/dx + velocityFactor dF/dv), one
// element at a time (range(2) = 0) or eight at once (1; the time is per element).
void morisonResidualCall(benchmark::State& state) {
  const bool crossing = state.range(0) != 0, tangent = state.range(1) != 0;
  const bool eight = state.range(2) != 0;
  pipelay::MorisonCoefficients c;
  c.diameter = steelPipe().outerDiameter;
  const std::vector<HydroElement> states = randomHydroElements(crossing);
  pipelay::MorisonElement batch[pipelay::kMorisonLanes];
  pipelay::Vector12d F[pipelay::kMorisonLanes];
  pipelay::Matrix12d K[pipelay::kMorisonLanes];
  size_t i = 0;
  const double velocityFactor = 20.0;
  for (auto _ : state) {
    if (!eight) {
      const HydroElement& s = states[i++ % states.size()];
      F[0] = pipelay::elementMorisonResidual(s.x1, s.x2, s.v1, s.v2, s.water1, s.water2, c, 0.0,
                                             velocityFactor, tangent ? &K[0] : nullptr);
    } else {
      for (int l = 0; l < pipelay::kMorisonLanes; ++l) {
        const HydroElement& s = states[(i + l) % states.size()];
        batch[l] = {s.x1, s.x2, s.v1, s.v2, &s.water1, &s.water2, c, 0.0};
      }
      i += pipelay::kMorisonLanes;
      pipelay::elementMorisonResiduals(pipelay::kMorisonLanes, batch, velocityFactor, F,
                                       tangent ? K : nullptr);
    }
    benchmark::DoNotOptimize(F);
    benchmark::DoNotOptimize(K);
  }
  state.SetItemsProcessed(state.iterations() * (eight ? pipelay::kMorisonLanes : 1));
  state.SetLabel(std::string(hydroLabel(crossing, tangent)) + (eight ? ", 8 at once" : ""));
}

void seaCall(benchmark::State& state) {
  const bool kinematics = state.range(0) != 0;
  pipelay::SpectrumDiscretisation d;
  d.components = 100;
  d.seed = 2019;
  const pipelay::WaveField sea = pipelay::WaveField::irregular(
      pipelay::WaterColumn(), pipelay::WaveSpectrum::piersonMoskowitz(3.0, 7.0), d, 110 * M_PI / 180);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> along(-200, 0), depth(-50, 2);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 64; ++i) points.emplace_back(along(random), 0.0, depth(random));
  size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& x = points[i % points.size()];
    const double t = 100 + 0.1 * (i++ % 1800);  // the J-lay's 180 s
    if (kinematics) {
      pipelay::SurfacePoint surface;
      pipelay::WaveKinematics k = sea.kinematicsBelowSurface(x, t, surface);
      benchmark::DoNotOptimize(k);
      benchmark::DoNotOptimize(surface);
    } else {
      pipelay::SurfacePoint surface = sea.surface(x.x(), x.y(), t);
      benchmark::DoNotOptimize(surface);
    }
  }
  state.SetLabel(kinematics ? "kinematics below the surface, with gradients" : "surface");
}

void elementArguments(benchmark::internal::Benchmark* b) {
  for (int implementation = 0; implementation < 2; ++implementation)
    for (int tangent : {1, 0}) b->Args({implementation, tangent});
}
void hydroArguments(benchmark::internal::Benchmark* b) {
  for (int crossing = 0; crossing < 2; ++crossing)
    for (int tangent : {1, 0}) b->Args({crossing, tangent});
}
void hydroBatchArguments(benchmark::internal::Benchmark* b) {
  for (int crossing = 0; crossing < 2; ++crossing)
    for (int tangent : {1, 0})
      for (int eight : {0, 1}) b->Args({crossing, tangent, eight});
}
void chainArguments(benchmark::internal::Benchmark* b) {
  for (long long elements : kChainLengths) b->Args({elements});
}
void chainAndImplementationArguments(benchmark::internal::Benchmark* b) {
  for (long long elements : kChainLengths)
    for (int implementation = 0; implementation < 2; ++implementation)
      b->Args({elements, implementation});
}
void chainAndSolverArguments(benchmark::internal::Benchmark* b) {
  for (long long elements : kChainLengths)
    for (int solver = 0; solver < 2; ++solver) b->Args({elements, solver});
}

}  // namespace

BENCHMARK(elementCall)->Apply(elementArguments)->Unit(benchmark::kMicrosecond);
BENCHMARK(elementBatchCall)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(buoyancyCall)->Apply(hydroArguments)->Unit(benchmark::kNanosecond);
BENCHMARK(morisonCall)->Apply(hydroArguments)->Unit(benchmark::kNanosecond);
BENCHMARK(morisonResidualCall)->Apply(hydroBatchArguments)->Unit(benchmark::kNanosecond);
BENCHMARK(seaCall)->Arg(1)->Arg(0)->Unit(benchmark::kNanosecond);
BENCHMARK(assembly)->Apply(chainArguments)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(elementLoop)->Apply(chainAndImplementationArguments)->Unit(benchmark::kMillisecond)
    ->MinTime(0.5);
BENCHMARK(newtonIteration)->Apply(chainAndSolverArguments)->Unit(benchmark::kMillisecond)
    ->MinTime(0.5);
BENCHMARK(linearSolve)->Apply(chainAndSolverArguments)->Unit(benchmark::kMillisecond)->MinTime(0.5);
