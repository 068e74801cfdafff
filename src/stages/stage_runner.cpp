#include "stages/stage_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "catalogue.h"
#include "vessel/vessel_module.h"
#include "waves/wave_field.h"
#include "waves/waves_module.h"
#include "io/result_writer.h"
#include "solver/parallel.h"

namespace pipelay {

namespace {

// A step is cut in half at most this many times before the stage is given up.
constexpr int kMaxCutBacks = 10;
// Floors of the step, as a share of a static stage and of a dynamic stage's time_step.
constexpr double kMinLoadStep = 1e-9, kMinTimeStep = 1e-6;

std::string describe(const SolveReport& r) {
  std::ostringstream s;
  s << (r.converged ? "converged" : "FAILED") << " in " << r.iterations.size() << " iterations";
  const auto tangents = std::count_if(r.iterations.begin(), r.iterations.end(),
                                      [](const NewtonIteration& it) { return it.newTangent; });
  if (tangents < static_cast<long>(r.iterations.size())) s << " (" << tangents << " new tangents)";
  if (!r.iterations.empty())
    s << ", |R| = " << r.iterations.back().residualNorm
      << ", eps = " << r.iterations.back().relativeUpdate;
  if (!r.converged) s << " (" << r.failure << ")";
  return s.str();
}

// Only the modules the scene names exist: an absent effect costs nothing. The sea state of a
// `waves` module joins the environment the later modules (vessel, ...) and every evaluation see;
// it comes first, so that it begins every step (preparing the step's surface) before the others.
std::vector<std::unique_ptr<PhysicsModule>> createModules(const Scene& scene, const Model& model,
                                                          Environment& environment) {
  std::vector<std::unique_ptr<PhysicsModule>> modules;
  for (const auto& [name, parameters] : scene.modules) {
    modules.push_back(findModule(name)->create(parameters, model, environment));
    if (const auto* waves = dynamic_cast<const Waves*>(modules.back().get())) {
      environment.waves = &waves->field();
      environment.stepSurface = &waves->stepSurface();
      std::rotate(modules.begin(), modules.end() - 1, modules.end());
    }
  }
  return modules;
}

}  // namespace

// What a stage's boundary conditions ask of one node.
struct StageRunner::Goal {
  int node = 0;
  std::array<bool, 6> held{};                  // held at the value the stage started with
  std::optional<Eigen::Vector3d> position;     // reached linearly over the stage
  std::optional<Eigen::Quaterniond> rotation;  // reached along the geodesic over the stage
  bool followVessel = false;                   // translations: the vessel's hang-off point
};

StageRunner::StageRunner(const Scene& scene, const Model& model, Timers& timers, int threads)
    : scene_(scene), model_(model), environment_(scene.environment),
      modules_(createModules(scene, model_, environment_)), timers_(timers),
      map_(DofMap::build(model_, mpiRank(), mpiSize())),
      problem_(model_, environment_, modules_, map_, timers, threads),
      configuration_(Configuration::reference(model_)) {
  for (const auto& module : modules_)
    if (auto* vessel = dynamic_cast<Vessel*>(module.get())) vessel_ = vessel;
  sea_ = environment_.waves;
  ScopedTimer timer(timers_, "solver setup");
  solver_ = std::make_unique<NewtonSolver>(problem_, scene.solver);
}

StageRunner::~StageRunner() = default;

const std::vector<int>& StageRunner::nodes(const NodeRef& ref) const {
  auto it = model_.nodeSets.find(ref.set);
  if (it == model_.nodeSets.end())
    throw StageFailure(ref.where + ": no node set named '" + ref.set + "'");
  return it->second;
}

std::vector<StageRunner::Goal> StageRunner::goals(const StageSpec& stage) const {
  std::map<int, Goal> byNode;
  for (const BoundaryConditionSpec& bc : stage.boundaryConditions)
    for (int n : nodes(bc.node)) {
      Goal& g = byNode[n];
      g.node = n;
      for (int i = 0; i < 6; ++i) g.held[i] = g.held[i] || bc.fixed[i];
      if (bc.displacement) g.position = model_.referencePosition[n] + *bc.displacement;
      g.followVessel = g.followVessel || bc.followVessel;
      if (bc.rotation)
        g.rotation = rotationQuaternion(*bc.rotation) * model_.referenceRotation[n];
    }
  std::vector<Goal> out;
  for (auto& [n, g] : byNode) out.push_back(g);
  return out;
}

std::vector<NodalConstraint> StageRunner::constraintsAt(const std::vector<Goal>& goals,
                                                        double lambda, double time,
                                                        bool dynamic) const {
  std::vector<NodalConstraint> out;
  for (int n = 0; n < model_.nodeCount(); ++n)
    if (!orphan_.empty() && orphan_[n]) {  // left without elements: held where it is
      NodalConstraint c;
      c.node = n;
      c.prescribed.fill(true);
      out.push_back(c);
    }
  for (const Goal& g : goals) {
    if (!orphan_.empty() && orphan_[g.node]) continue;
    NodalConstraint c;
    c.node = g.node;
    const Eigen::Vector3d& x0 = stageStart_.position[g.node];
    const Eigen::Vector3d& x = configuration_.position[g.node];
    Eigen::Vector3d target = g.position ? x0 + lambda * (*g.position - x0) : x0;
    if (g.followVessel) {
      // A static stage brings the nodes onto the hang-off point (where it is at this time); a
      // dynamic one keeps them on it.
      const Eigen::Vector3d hangOff = vessel_->hangOff(time);
      target = dynamic ? hangOff : x0 + lambda * (hangOff - x0);
    }
    for (int i = 0; i < 3; ++i) {
      c.prescribed[i] = g.held[i] || g.position.has_value() || g.followVessel;
      c.increment[i] = target[i] - x[i];
    }
    const Eigen::Quaterniond& r0 = stageStart_.rotation[g.node];
    Eigen::Quaterniond targetRotation = r0;
    if (g.rotation)
      targetRotation = rotationQuaternion(lambda * rotationVector(*g.rotation * r0.inverse())) * r0;
    // With all three rotations prescribed the increment turns the triad onto its target; a partial
    // hold keeps the held components of the increment at zero.
    const bool allRotations = g.rotation || (g.held[3] && g.held[4] && g.held[5]);
    const Eigen::Vector3d turn =
        allRotations ? rotationVector(targetRotation * configuration_.rotation[g.node].inverse())
                     : Eigen::Vector3d::Zero();
    for (int i = 3; i < 6; ++i) {
      c.prescribed[i] = g.held[i] || g.rotation.has_value();
      c.increment[i] = turn[i - 3];
    }
    out.push_back(c);
  }
  return out;
}

std::vector<NodalLoad> StageRunner::loadsAt(const std::map<LoadKey, Vector6d>& from,
                                            const std::map<LoadKey, Vector6d>& to,
                                            double lambda) const {
  std::map<LoadKey, Vector6d> all;
  for (const auto& [key, value] : from) all[key] = (1 - lambda) * value;
  for (const auto& [key, value] : to) {
    auto it = all.find(key);
    all[key] = (it == all.end() ? Vector6d::Zero() : it->second) + lambda * value;
  }
  std::vector<NodalLoad> out;
  for (const auto& [key, value] : all) {
    NodalLoad load;
    load.node = key.first;
    load.follower = key.second;
    load.force = value.head<3>();
    load.moment = value.tail<3>();
    out.push_back(load);
  }
  return out;
}

// What every stage starts with: its writer (root only), its supports and the loads it ramps to.
struct StageRunner::StageSetup {
  std::unique_ptr<StageWriter> writer;
  std::vector<Goal> goals;
  std::map<LoadKey, Vector6d> target;
};

StageRunner::StageSetup StageRunner::beginStage(const StageSpec& stage, int index,
                                                const RunOptions& options) {
  StageSetup setup;
  if (mpiRank() == 0 && !options.outputDirectory.empty())
    setup.writer =
        std::make_unique<StageWriter>(options.outputDirectory, index, stage.name, scene_.output);
  // What the stage changes when it starts (not when a checkpoint inside it is resumed: the
  // checkpoint holds the changed state).
  if (!resume_) {
    releaseSegments(stage);
    if (stage.vesselSpeed) vessel_->changeSpeed(*stage.vesselSpeed, configuration_.time);
  }
  stageStart_ = configuration_;
  setup.goals = goals(stage);
  setup.target = stageLoads(stage);
  return setup;
}

void StageRunner::runStatic(const StageSpec& stage, int index, const RunOptions& options) {
  const bool root = mpiRank() == 0;
  StageSetup setup = beginStage(stage, index, options);
  std::unique_ptr<StageWriter>& writer = setup.writer;
  const std::vector<Goal>& stageGoals = setup.goals;
  const std::map<LoadKey, Vector6d>& target = setup.target;

  // Module loads ramp in the first stage and act in full afterwards.
  auto moduleFactor = [&](double lambda) { return index == 0 ? lambda : 1.0; };
  const int winch = stage.winch ? segmentIndex(stage.winch->segment) : -1;
  const double winchStart = winch >= 0 ? segmentLength(winch) : 0;
  double lambda = 0, step = 1.0, lastStep = 0;
  std::vector<double> lastIncrement;  // of the last converged step in this stage
  int attempt = 0, steps = 0, iterations = 0, cutBacks = 0;
  size_t next = 0;
  while (next < stage.loadFactors.size()) {
    const double goal = stage.loadFactors[next];
    const double trial = std::min(goal, lambda + step);
    if (winch >= 0) setSegmentLength(winch, winchStart + trial * stage.winch->payOut);
    const auto constraints = constraintsAt(stageGoals, trial, configuration_.time, false);
    problem_.setStep(configuration_, moduleFactor(trial), constraints,
                     loadsAt(loads_, target, trial));
    // Secant predictor: the last step's increment, scaled to this step's size.
    std::vector<double> predictor;
    if (!lastIncrement.empty()) {
      predictor = lastIncrement;
      for (double& v : predictor) v *= (trial - lambda) / lastStep;
    }
    // Without one (a stage's first step), Newton starts with the prescribed DOF moved and the rest
    // where it was. Where that fails, the step is tried once more from the start state itself,
    // before it is cut back: Newton's first iteration then spreads the prescribed motion over the
    // structure (StaticProblem::initialIncrement). Neither start is the better one everywhere: the
    // first fails when the motion strains short elements next to the moved node (2 cm elements,
    // the 10^4-element J-lay), the second when the start's tangent is nearly singular (a slack
    // cable left hanging by a released support, inputs/installation/laydown.yaml).
    const std::vector<double> still(predictor.empty() ? 6 * model_.nodeCount() : 0, 0.0);
    const std::vector<double>* first = predictor.empty() ? &still : &predictor;
    const std::vector<double>* fromStart = nullptr;
    std::vector<double> increment;
    Configuration accepted;
    SolveReport report;
    for (const std::vector<double>* start : {first, fromStart}) {
      std::vector<double> x = problem_.initialIncrement(start);
      report = solver_->solve(x);
      if (report.converged) {
        increment = allGather(x);
        accept(increment, report, accepted);
      }
      timers_.add("solver linear", report.linearSolveSeconds);
      timers_.add("solver evaluate", report.evaluateSeconds);
      ++attempt;
      if (writer) writer->recordStep({attempt, trial, report.converged, report});
      if (root && !options.quiet)
        std::printf("stage %s: step %d, load factor %.6g: %s\n", stage.name.c_str(), attempt,
                    trial, describe(report).c_str());
      if (report.converged || !predictor.empty()) break;
    }

    if (!report.converged) {
      step = 0.5 * (trial - lambda);
      // Failures between successes can shrink the step without end: give up at a floor too.
      if (++cutBacks > kMaxCutBacks || step < kMinLoadStep) {
        std::ostringstream s;
        s << "stage '" << stage.name << "': no convergence from load factor " << lambda << " to "
          << trial << " after " << cutBacks << " cut-backs of the step"
          << (step < kMinLoadStep ? " (the step fell below 1e-9 of the stage)" : "")
          << "; last attempt: " << report.failure;
        throw StageFailure(s.str());
      }
      if (root && !options.quiet)
        std::printf("stage %s: cutting the step back to %.6g\n", stage.name.c_str(), step);
      continue;
    }
    ++steps;
    iterations += static_cast<int>(report.iterations.size());
    reports_.push_back(report);
    configuration_ = std::move(accepted);
    problem_.commit(configuration_);
    if (options.onStep) options.onStep(configuration_);
    lastIncrement = std::move(increment);
    lastStep = trial - lambda;
    cutBacks = 0;
    step *= 2;  // grow again after a success; the schedule caps it
    lambda = trial;
    if (std::abs(lambda - goal) <= 1e-12) ++next;

    reactions_ = problem_.reactions(configuration_);
    const ElementResults results = problem_.elementResults(configuration_);
    acceptedFigures(stage, reactions_, results);
    if (writer) {
      ScopedTimer timer(timers_, "output");
      writer->writeFrame(lambda, model_, configuration_, results, reactions_);
    }
  }
  finishStage(stage, target, 1.0, steps, iterations, writer.get());
}

std::map<StageRunner::LoadKey, Vector6d> StageRunner::stageLoads(const StageSpec& stage) const {
  std::map<LoadKey, Vector6d> target;
  for (const NodalLoadSpec& l : stage.loads)
    for (int n : nodes(l.node)) {
      Vector6d& v = target.try_emplace({n, l.follower}, Vector6d::Zero()).first->second;
      v.head<3>() += l.force;
      v.tail<3>() += l.moment;
    }
  return target;
}

bool StageRunner::accept(const std::vector<double>& increment, SolveReport& report,
                         Configuration& next) {
  problem_.applyIncrement(increment, next);
  const std::string missed = problem_.missedPrescribed(increment);  // collective
  const std::string rejected = problem_.checkConverged(next);       // collective
  const std::string& reason = missed.empty() ? rejected : missed;
  if (reason.empty()) return true;
  report.converged = false;
  report.failure = "converged to a state the model rejects: " + reason;
  return false;
}

void StageRunner::finishStage(const StageSpec& stage, const std::map<LoadKey, Vector6d>& target,
                              double lambda, int steps, int iterations, StageWriter* writer) {
  // The nodal loads now acting: the stage's, or as far as they had got when it stopped early.
  std::map<LoadKey, Vector6d> acting;
  for (const NodalLoad& load : loadsAt(loads_, target, lambda)) {
    Vector6d v;
    v << load.force, load.moment;
    acting[{load.node, load.follower}] = v;
  }
  loads_ = acting;
  if (writer) {
    {
      ScopedTimer timer(timers_, "output");
      writer->finish();
    }
    // Not part of the run's wall time, unless the solver had to wait for it in finish().
    if (writer->backgroundFrames() > 0)
      timers_.add("output frames, background thread", writer->backgroundSeconds(),
                  writer->backgroundFrames());
  }
  stageLines_.push_back({"stage " + stage.name + " steps", double(steps), ""});
  // The modules' figures at the end of every stage (the lay figures of each phase, say).
  SummaryLines figures;
  problem_.addSummary(configuration_, reactions_, figures);
  addWinchFigures(stage, reactions_, figures);
  for (const SummaryLine& line : figures)
    stageLines_.push_back({"stage " + stage.name + " " + line.label, line.value, line.unit});
  stageLines_.push_back({"stage " + stage.name + " newton iterations", double(iterations), ""});
}

const SummaryLines& StageRunner::acceptedFigures(const StageSpec& stage,
                                                 const std::vector<Vector6d>& reactions,
                                                 const ElementResults& results) {
  SummaryLines& figures = stepFigures_;
  figures.clear();
  problem_.addSummary(configuration_, reactions, figures);
  addWinchFigures(stage, reactions, figures);
  updateEnvelope(figures, results);
  return figures;
}

void StageRunner::recordHistory(const StageSpec& stage, const std::vector<Vector6d>& reactions,
                                const ElementResults& results, StageWriter* writer) {
  // The modules' figures (top tension, touchdown, ...) and the chosen nodes' displacements.
  const SummaryLines& figures = acceptedFigures(stage, reactions, results);
  if (!writer) return;
  // The columns are named at a stage's first row, and again when the figures change (a line's
  // seabed figures appear when it first touches down); comparing the labels costs no strings.
  bool same = writer->hasHistoryColumns() && figures.size() == historyLabels_.size();
  for (size_t i = 0; same && i < figures.size(); ++i) same = figures[i].label == historyLabels_[i];
  if (!same) {
    historyLabels_.clear();
    std::vector<std::string> names;
    for (const SummaryLine& f : figures) {
      historyLabels_.push_back(f.label);
      std::string name = f.label + (f.unit.empty() ? "" : "_" + f.unit);
      for (char& ch : name)
        if (ch == ' ' || ch == '/') ch = '_';
      names.push_back(name);
    }
    const char* axis[3] = {"ux_m", "uy_m", "uz_m"};
    historyNodes_.clear();
    for (const NodeRef& ref : stage.history) {
      const std::vector<int>& set = nodes(ref);
      for (int n : set) {
        historyNodes_.push_back(n);
        for (int i = 0; i < 3; ++i)
          names.push_back(ref.set + (set.size() > 1 ? "_" + std::to_string(n) : "") + "_" + axis[i]);
      }
    }
    writer->setHistoryColumns(names);
  }
  std::vector<double>& values = historyValues_;  // kept from step to step
  values.clear();
  for (const SummaryLine& f : figures) values.push_back(f.value);
  for (int n : historyNodes_)
    for (int i = 0; i < 3; ++i)
      values.push_back(configuration_.position[n][i] - model_.referencePosition[n][i]);
  writer->recordHistory(configuration_.time, values);
}

void StageRunner::runDynamic(const StageSpec& stage, int index, const RunOptions& options) {
  const bool root = mpiRank() == 0;
  StageSetup setup = beginStage(stage, index, options);
  std::unique_ptr<StageWriter>& writer = setup.writer;
  const std::vector<Goal>& stageGoals = setup.goals;
  const std::map<LoadKey, Vector6d>& target = setup.target;
  TimeStep step;
  step.alpha = stage.alpha;
  problem_.setTimeStep(nullptr);
  problem_.setDynamics(stage.consistentMass, stage.rayleighMass, stage.rayleighStiffness);
  double t0 = configuration_.time, t = 0, dt = stage.timeStep;
  int steps = 0, iterations = 0, cutBacks = 0, attempt = 0;
  // A winch pays out at a constant rate: its length grows with each accepted step.
  const int winch = stage.winch ? segmentIndex(stage.winch->segment) : -1;
  const double winchSpeed =
      !stage.winch ? 0.0 : stage.winch->bySpeed ? stage.winch->speed : stage.winch->payOut / stage.duration;
  double winchLength = winch >= 0 ? segmentLength(winch) : 0;
  if (resume_) {
    // Picked up from a checkpoint inside this stage: its clock, step size and HHT history.
    stageStart_ = resume_->stageStart;
    t0 = resume_->t0;
    t = resume_->t;
    dt = resume_->dt;
    steps = resume_->steps;
    iterations = resume_->iterations;
    cutBacks = resume_->cutBacks;
    attempt = resume_->attempt;
    winchLength = resume_->winchLength;
    for (int r = 0; r < map_.graph.ownedCount(); ++r)
      for (int i = 0; i < 6; ++i)
        step.previousForce.push_back(resume_->previousForce[6 * map_.graph.ownedNodes[r] + i]);
    resume_.reset();
  } else {
    // Start consistent with the state: prescribed DOF move as the stage prescribes from its first
    // instant (a node on the vessel with the vessel, a held one not at all: the last stage may
    // have moved them otherwise); then M a0 = -F(x0) on the free DOF with mass. A state whose
    // residual meets the solver's own convergence test is in equilibrium and starts at rest: what
    // is left of F there is round-off and tolerance, which M^-1 would turn into accelerations the
    // first steps cannot follow (on the 2.6 kg nodes of 2 cm elements, 50 N of round-off is
    // 19 m/s^2: the 10^4-element J-lay cut its first steps back again and again).
    const auto constraints0 = constraintsAt(stageGoals, 0.0, t0, true);
    std::vector<std::array<bool, 6>> prescribed(model_.nodeCount());
    for (const NodalConstraint& c : constraints0) prescribed[c.node] = c.prescribed;
    std::vector<Vector6d> prescribedAcceleration(model_.nodeCount(), Vector6d::Zero());
    for (int n = 0; n < model_.nodeCount(); ++n)
      for (int i = 0; i < 6; ++i)
        if (prescribed[n][i]) configuration_.velocity[n][i] = 0;
    for (const Goal& g : stageGoals) {
      if (!orphan_.empty() && orphan_[g.node]) continue;
      if (g.followVessel) {
        const PointMotion m = vessel_->hangOffMotion(t0);
        configuration_.velocity[g.node].head<3>() = m.velocity;
        prescribedAcceleration[g.node].head<3>() = m.acceleration;
      } else if (g.position) {
        configuration_.velocity[g.node].head<3>() =
            (*g.position - configuration_.position[g.node]) / stage.duration;
      }
    }
    problem_.setStep(configuration_, 1.0, constraints0, loadsAt(loads_, target, 0.0));
    step.previousForce = problem_.force(configuration_);
    const std::vector<double> f0 = allGather(step.previousForce);
    double unbalanced = 0;  // |F| on the free DOF
    for (int n = 0; n < model_.nodeCount(); ++n)
      for (int i = 0; i < 6; ++i)
        if (!prescribed[n][i]) unbalanced += f0[6 * n + i] * f0[6 * n + i];
    const NonlinearProblem::ResidualScale scale = problem_.residualScale();
    const double limit = scene_.solver.residualTolerance * std::sqrt(globalSum(scale.forceSquared)) +
                         std::sqrt(globalSum(scale.roundOffSquared));
    configuration_.acceleration = std::sqrt(unbalanced) <= limit
                                      ? std::vector<Vector6d>(model_.nodeCount(), Vector6d::Zero())
                                      : problem_.accelerations(f0, prescribed);
    for (int n = 0; n < model_.nodeCount(); ++n)
      for (int i = 0; i < 6; ++i)
        if (prescribed[n][i]) configuration_.acceleration[n][i] = prescribedAcceleration[n][i];
  }
  problem_.setTimeStep(&step);
  // One report per accepted step: room for the stage's steps at its time step (each report moved
  // on growth had cost 1 % of a J-lay step).
  reports_.reserve(reports_.size() + static_cast<size_t>(std::ceil((stage.duration - t) / dt)) + 1);
  const double interval = stage.checkpointInterval;
  bool stopped = false;  // by stop_when
  Configuration next;  // each accepted step's end state
  while (t < stage.duration * (1 - 1e-12)) {
    const double h = std::min(dt, stage.duration - t);
    const double lambda = (t + h) / stage.duration;
    step.dt = h;
    step.time = t0 + t + h;
    // The winch's pay-out over the step: its speed at the step's middle (ramped in smoothly).
    const double payOut =
        winch >= 0 ? winchSpeed * seaRamp(stage.winch->ramp, t + 0.5 * h).value * h : 0.0;
    if (winch >= 0) setSegmentLength(winch, winchLength + payOut);
    problem_.setStep(configuration_, 1.0, constraintsAt(stageGoals, lambda, step.time, true),
                     loadsAt(loads_, target, lambda));
    // Predictor: constant acceleration over the step, for every DOF, prescribed ones included.
    // Putting the prescribed increments in instead (the vessel's exact motion) would kink the
    // start at the support: the node next to the vessel's is extrapolated with the same Newmark
    // rates as the vessel's node, which lag the vessel's motion by O((gamma - 1/2) h^2 a), ~10 um
    // per step in the ramped-in J-lay sea. Against the 12 EI / L^3 of a 2 cm element (6e13 N/m)
    // that is 4e8 N at the first iterate, whose Newton step strains the top element so much that
    // the 10^4-element J-lay took 4-5 iterations per step instead of 2-3 (and a 1000-element pipe
    // hanging from a vessel in a 3 m sea cut its steps back again and again). Newton's first
    // iteration meets the prescribed increments exactly and spreads the ~10 um over the pipe.
    std::vector<double> predictor(6 * model_.nodeCount());
    for (int n = 0; n < model_.nodeCount(); ++n)
      Eigen::Map<Vector6d>(predictor.data() + 6 * n) =
          h * configuration_.velocity[n] + 0.5 * h * h * configuration_.acceleration[n];
    // Then the modules correct it where they know better: a node on the seabed's stiff springs
    // does not sink into it or leave it by more than its penetration (Seabed::correctPrediction).
    problem_.correctPrediction(predictor);
    std::vector<double> x = problem_.initialIncrement(&predictor, true);
    SolveReport report = solver_->solve(x);
    timers_.add("solver linear", report.linearSolveSeconds);
    timers_.add("solver evaluate", report.evaluateSeconds);
    ++attempt;
    std::vector<double> increment;
    if (report.converged) {
      increment = allGather(x);
      accept(increment, report, next);
    }
    if (writer) writer->recordStep({attempt, step.time, report.converged, report});
    if (!report.converged) {
      dt = 0.5 * h;
      if (root && !options.quiet)
        std::printf("stage %s: t = %.6g s: %s; cutting the time step to %.6g s\n", stage.name.c_str(),
                    step.time, describe(report).c_str(), dt);
      if (++cutBacks > kMaxCutBacks || dt < kMinTimeStep * stage.timeStep)
        throw StageFailure("stage '" + stage.name + "': no convergence at t = " +
                           std::to_string(step.time) + " s after " + std::to_string(cutBacks) +
                           " cut-backs of the time step" +
                           (dt < kMinTimeStep * stage.timeStep ? " (down to 1e-6 of time_step)" : "") +
                           "; last attempt: " + report.failure);
      continue;
    }
    problem_.newmarkRates(increment, next);
    next.time = step.time;
    std::swap(configuration_, next);  // next keeps the old state's storage for the next step
    problem_.commit(configuration_);
    if (options.onStep) options.onStep(configuration_);
    step.previousForce = problem_.endForce(x, configuration_);
    winchLength += payOut;
    t += h;
    ++steps;
    iterations += static_cast<int>(report.iterations.size());
    reports_.push_back(report);
    dt = std::min(stage.timeStep, 2 * dt);  // after a cut-back, grow back with every success
    cutBacks = 0;
    stopped = stage.stopWhen && stopConditionMet(stage);
    const bool last = stopped || t >= stage.duration * (1 - 1e-12);
    // On every rank: the figures need the reactions (collective).
    const std::vector<Vector6d>& reactions = problem_.reactions(configuration_, &step.previousForce);
    ElementResults& results = stepResults_;  // refilled at every step, without allocating
    problem_.elementResults(configuration_, results);
    recordHistory(stage, reactions, results, writer.get());
    if (steps % stage.outputEvery == 0 || last) {
      reactions_ = reactions;
      if (writer) {
        ScopedTimer timer(timers_, "output");
        writer->writeFrame(configuration_.time, model_, configuration_, results, reactions_);
      }
    }
    if (root && !options.quiet && (steps % stage.outputEvery == 0 || last))
      std::printf("stage %s: t = %.6g s, %zu iterations\n", stage.name.c_str(), step.time,
                  report.iterations.size());
    const bool due = (stage.checkpointEvery > 0 && steps % stage.checkpointEvery == 0) ||
                     (interval > 0 && std::floor(t / interval) > std::floor((t - h) / interval));
    if (due && !last && !checkpointDirectory_.empty()) {
      const DynamicProgress progress{t0, t, dt, steps, iterations, cutBacks, attempt,
                                     allGather(step.previousForce), stageStart_, winchLength};
      char name[96];
      std::snprintf(name, sizeof name, "%02d_%s_step%07d.h5", index + 1, stage.name.c_str(), steps);
      writeCheckpointFile(checkpointDirectory_, name, index, &progress);
      // Keep the last two: the newest, and the one before in case the newest is damaged.
      stageCheckpoints_.push_back(checkpointDirectory_ + "/" + name);
      if (stageCheckpoints_.size() > 2) {
        // After the newest is written (the checkpoints' jobs run in order), not while it is.
        if (root)
          checkpointWriter_.submit([old = stageCheckpoints_.front()] { std::filesystem::remove(old); });
        stageCheckpoints_.erase(stageCheckpoints_.begin());
      }
    }
    if (stopped) {
      if (root && !options.quiet)
        std::printf("stage %s: stopped at t = %.6g s: %s %s %g m\n", stage.name.c_str(), step.time,
                    stage.stopWhen->node.set.c_str(), stage.stopWhen->below ? "below" : "above",
                    stage.stopWhen->height);
      break;
    }
  }
  problem_.setTimeStep(nullptr);
  problem_.setDynamics(false, 0, 0);
  finishStage(stage, target, stopped ? t / stage.duration : 1.0, steps, iterations, writer.get());
}

int StageRunner::segmentIndex(const std::string& name) const {
  for (size_t i = 0; i < model_.segments.size(); ++i)
    if (model_.segments[i].name == name) return static_cast<int>(i);
  throw StageFailure("no segment named '" + name + "'");
}

double StageRunner::segmentLength(int segment) const {
  const Segment& s = model_.segments[segment];
  double length = 0;
  for (int e = s.firstElement; e < s.firstElement + s.elementCount; ++e)
    length += model_.elements[e].restLength;
  return length;
}

void StageRunner::setSegmentLength(int segment, double length) {
  const Segment& s = model_.segments[segment];
  if (!(length > 0))
    throw StageFailure("winch: segment '" + s.name + "' paid in to an unstretched length of " +
                       std::to_string(length) + " m");
  for (int e = s.firstElement; e < s.firstElement + s.elementCount; ++e)
    model_.elements[e].restLength = length / s.elementCount;
  problem_.refreshElements();  // the mass follows the length
}

void StageRunner::releaseSegments(const StageSpec& stage) {
  for (const std::string& name : stage.release) {
    const Segment& s = model_.segments[segmentIndex(name)];
    for (int e = s.firstElement; e < s.firstElement + s.elementCount; ++e)
      model_.elements[e].active = false;
  }
  if (!stage.release.empty()) findOrphans(true);
}

void StageRunner::findOrphans(bool atRest) {
  orphan_.assign(model_.nodeCount(), 1);
  for (const BeamElement& e : model_.elements)
    if (e.active)
      for (int node : e.node) orphan_[node] = 0;
  for (int n = 0; n < model_.nodeCount() && atRest; ++n)
    if (orphan_[n]) {
      configuration_.velocity[n].setZero();
      configuration_.acceleration[n].setZero();
    }
  problem_.refreshElements();
}

void StageRunner::addWinchFigures(const StageSpec& stage, const std::vector<Vector6d>& reactions,
                                  SummaryLines& lines) const {
  if (!stage.winch) return;
  const int index = segmentIndex(stage.winch->segment);
  const Segment& s = model_.segments[index];
  const BeamElement& last = model_.elements[s.firstElement + s.elementCount - 1];
  const int end = last.node[1];
  const Eigen::Vector3d pull = reactions[end].head<3>();
  double tension = 0;
  if (pull.norm() > 0) {
    // The reaction is the residual of the held node, F_int - F_ext: for a cable in tension it
    // points out of the cable, along its last element.
    const Eigen::Vector3d axis =
        (configuration_.position[end] - configuration_.position[last.node[0]]).normalized();
    tension = pull.dot(axis);
  } else {
    const ElementResults results = problem_.elementResults(configuration_);
    for (size_t c = 0; c < results.names.size(); ++c)
      if (results.names[c] == "wall tension") tension = results.values[c][s.firstElement + s.elementCount - 1];
  }
  lines.add("winch " + s.name, " tension", tension / 1e3, "kN");
  lines.add("winch " + s.name, " length", segmentLength(index), "m");
}

bool StageRunner::stopConditionMet(const StageSpec& stage) const {
  const StopCondition& c = *stage.stopWhen;
  for (int n : nodes(c.node)) {
    const double z = configuration_.position[n].z();
    if (c.below ? z < c.height : z > c.height) return true;
  }
  return false;
}

void StageRunner::updateEnvelope(const SummaryLines& figures,
                                 const ElementResults& results) {
  // The entries of these columns and figures, found by name only when the names change (a line's
  // seabed figures appear when it first touches down): at every time step, no string look-ups.
  const size_t count = results.names.size() + figures.size();
  const auto name = [&](size_t i) -> const std::string& {
    return i < results.names.size() ? results.names[i] : figures[i - results.names.size()].label;
  };
  bool same = envelopeKeys_.size() == count;
  for (size_t i = 0; same && i < count; ++i) same = envelopeKeys_[i] == name(i);
  if (!same) {
    envelopeKeys_.clear();
    for (size_t i = 0; i < count; ++i) envelopeKeys_.push_back(name(i));
    envelopeSlots_.assign(count, nullptr);
    for (size_t i = 0; i < count; ++i) {
      const auto it = envelope_.find(envelopeKeys_[i]);
      if (it != envelope_.end()) envelopeSlots_[i] = &it->second;
    }
  }
  auto add = [&](size_t i, double min, double max, const std::string& unit) {
    Extremes*& slot = envelopeSlots_[i];
    if (!slot) {
      const auto [it, fresh] = envelope_.try_emplace(envelopeKeys_[i], Extremes{min, max, unit});
      slot = &it->second;
      if (fresh) return;
    }
    slot->min = std::min(slot->min, min);
    slot->max = std::max(slot->max, max);
  };
  // Each column's extremes over the elements first.
  for (size_t c = 0; c < results.names.size(); ++c) {
    double min = std::numeric_limits<double>::infinity(), max = -min;
    for (int e = 0; e < model_.elementCount(); ++e) {
      if (!model_.elements[e].active) continue;
      min = std::min(min, results.values[c][e]);
      max = std::max(max, results.values[c][e]);
    }
    if (min <= max) add(c, min, max, results.units[c]);
  }
  for (size_t f = 0; f < figures.size(); ++f)
    if (figures[f].label.find(" node") == std::string::npos)
      add(results.names.size() + f, figures[f].value, figures[f].value, figures[f].unit);
}

std::vector<SummaryLine> StageRunner::run(const RunOptions& options) {
  checkpointDirectory_ = options.checkpointDirectory;
  if (checkpointDirectory_.empty() && !options.outputDirectory.empty())
    checkpointDirectory_ = options.outputDirectory + "/checkpoints";
  if (!checkpointDirectory_.empty() && mpiRank() == 0) {
    findCheckpointFiles();  // before any stage runs
    if (mpiRunning()) {
      // HDF5's initialisation registers with MPI, which only this thread may call.
      ScopedTimer timer(timers_, "checkpoint plugin load");
      loadCheckpointFiles();
    } else {
      // On the checkpoints' thread, while the first stage runs.
      checkpointWriter_.submit([this] {
        const auto start = std::chrono::steady_clock::now();
        loadCheckpointFiles();
        checkpointLoadSeconds_ =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      });
    }
  }
  size_t first = 0;
  if (options.restart) first = static_cast<size_t>(restore(*options.restart, options.fromStage));
  // The sea moves only in dynamic stages: static stages (setting the pipe up) are in still water,
  // the vessel's hang-off point at the stage's time aside.
  for (size_t i = first; i < scene_.stages.size(); ++i) {
    const StageSpec& stage = scene_.stages[i];
    const bool dynamic = stage.type == "dynamic";
    environment_.waves = dynamic ? sea_ : nullptr;
    problem_.setInactiveModules(stage.inactiveModules);
    stageCheckpoints_.clear();
    if (dynamic) runDynamic(stage, static_cast<int>(i), options);
    else runStatic(stage, static_cast<int>(i), options);
    if (!checkpointDirectory_.empty()) {
      char name[96];
      std::snprintf(name, sizeof name, "%02d_%s_end.h5", static_cast<int>(i) + 1, stage.name.c_str());
      writeCheckpointFile(checkpointDirectory_, name, static_cast<int>(i), nullptr);
    }
  }
  const auto settling = std::chrono::steady_clock::now();
  settleCheckpoints();  // the last one (its time joins the checkpoints', not as a call of its own)
  timers_.entry("checkpoint").seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - settling).count();
  // Read after settleCheckpoints: the jobs that wrote them have finished.
  if (checkpointLoadSeconds_ > 0)
    timers_.add("checkpoint plugin load, background thread", checkpointLoadSeconds_);
  if (checkpointsWritten_ > 0)
    timers_.add("checkpoints, background thread",
                checkpointWriter_.jobSeconds() - checkpointLoadSeconds_, checkpointsWritten_);
  environment_.waves = sea_;
  problem_.setInactiveModules({});
  std::vector<SummaryLine> lines = summary();
  if (mpiRank() == 0 && !options.outputDirectory.empty()) writeSummary(options.outputDirectory, lines);
  return lines;
}

std::vector<SummaryLine> StageRunner::summary() const {
  std::vector<SummaryLine> lines = stageLines_;
  // Over all stages: the extremes every accepted step reached.
  for (const auto& [label, e] : envelope_) {
    lines.push_back({"envelope max " + label, e.max, e.unit});
    lines.push_back({"envelope min " + label, e.min, e.unit});
  }
  const ElementResults results = problem_.elementResults(configuration_);
  for (size_t c = 0; c < results.names.size(); ++c) {
    std::vector<double> v;  // of the elements in play
    for (int e = 0; e < model_.elementCount(); ++e)
      if (model_.elements[e].active) v.push_back(results.values[c][e]);
    if (v.empty()) continue;
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    lines.push_back({"max " + results.names[c], *hi, results.units[c]});
    lines.push_back({"min " + results.names[c], *lo, results.units[c]});
  }
  for (const Line& line : model_.lines) {
    const Eigen::Vector3d& x = configuration_.position[line.lastNode];
    const char* axis[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) lines.push_back({line.name + ".end " + axis[i], x[i], "m"});
  }
  SummaryLines figures;
  problem_.addSummary(configuration_, reactions_, figures);
  lines.insert(lines.end(), figures.begin(), figures.end());
  // Summed support reactions per node set named in the last stage's boundary conditions.
  if (!scene_.stages.empty())
    for (const BoundaryConditionSpec& bc : scene_.stages.back().boundaryConditions) {
      Vector6d sum = Vector6d::Zero();
      for (int n : nodes(bc.node)) sum += reactions_[n];
      const char* names[6] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
      for (int i = 0; i < 6; ++i)
        lines.push_back({"reaction " + bc.node.set + " " + names[i], sum[i], i < 3 ? "N" : "N m"});
    }
  return lines;
}

}  // namespace pipelay
