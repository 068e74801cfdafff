#include "stages/static_problem.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "solver/parallel.h"

namespace pipelay {

std::vector<ElementMass> elementMasses(const Model& model, bool consistent) {
  std::vector<ElementMass> out;
  for (const BeamElement& e : model.elements) {
    const PipeSection& s = model.sections[e.section];
    const double m = s.totalMassPerLength() * e.restLength;
    // rho I per metre about a diameter, with the wall's density (derived from mass_per_length
    // so that an override carries over).
    const double ro = 0.5 * s.outerDiameter, ri = ro - s.wallThickness;
    const double I = 0.25 * 3.14159265358979323846 * (ro * ro * ro * ro - ri * ri * ri * ri);
    const double j = s.wallArea() > 0 ? s.massPerLength / s.wallArea() * I * e.restLength / 2 : 0;
    if (!e.active)
      out.push_back(ElementMass{});  // released: no mass either
    else
      out.push_back(consistent ? ElementMass{m / 3, m / 6, j} : ElementMass{m / 2, 0, j});
  }
  return out;
}

std::vector<Vector6d> lumpedMass(const Model& model) {
  std::vector<Vector6d> mass(model.nodeCount(), Vector6d::Zero());
  const std::vector<ElementMass> elements = elementMasses(model, false);
  for (int e = 0; e < model.elementCount(); ++e) {
    const ElementMass& m = elements[e];
    for (int node : model.elements[e].node) mass[node] += (Vector6d() << m.d, m.d, m.d, m.j, m.j, m.j).finished();
  }
  return mass;
}

StaticProblem::StaticProblem(const Model& model, const Environment& environment,
                             const std::vector<std::unique_ptr<PhysicsModule>>& modules,
                             const DofMap& map, Timers& timers, int threads)
    : model_(model), environment_(environment), modules_(modules), map_(map),
      worker_(threads > 1 ? std::make_unique<WorkerThread>() : nullptr),
      ranges_(worker_ ? std::make_unique<WorkerRanges>(*worker_) : nullptr),
      rotationTangent_(map.graph.overlapCount(), Eigen::Matrix3d::Identity()) {
  const int rows = map.graph.ownedCount(), split = worker_ ? rows / 2 : rows;
  for (const auto& module : modules_) moduleTime_.push_back(&timers.entry("module " + module->name()));
  parts_.push_back(std::make_unique<Part>(map, 0, split));
  parts_[0]->times = moduleTime_;
  if (worker_) {
    // Its own timers, added to the first part's after each evaluation (Timers are not shared
    // between threads).
    parts_.push_back(std::make_unique<Part>(map, split, rows));
    parts_[1]->ownTimes.resize(modules_.size());
    for (Timers::Entry& e : parts_[1]->ownTimes) parts_[1]->times.push_back(&e);
  }
  refreshElements();
}

const StaticProblem::Part& StaticProblem::partOf(int row) const {
  return *parts_[parts_.size() > 1 && row >= parts_[1]->assembler.firstRow() ? 1 : 0];
}

NonlinearProblem::ResidualScale StaticProblem::residualScale() const {
  // Row by row in row order: the same sums whatever the parts.
  ResidualScale scale;
  for (int r = 0; r < map_.graph.ownedCount(); ++r) {
    const Assembler& a = partOf(r).assembler;
    scale.forceSquared += a.forceSquared(r);
    scale.roundOffSquared += a.roundOffSquared(r);
  }
  return scale;
}

void StaticProblem::setStep(const Configuration& start, double moduleLoadFactor,
                            std::vector<NodalConstraint> constraints, std::vector<NodalLoad> loads) {
  start_ = start;
  trial_ = start;
  moduleLoadFactor_ = moduleLoadFactor;
  constraints_ = std::move(constraints);
  loads_ = std::move(loads);
  const EvaluationContext context = startContext(ranges_.get());
  for (size_t m = 0; m < modules_.size(); ++m) {
    if (!active(*modules_[m])) continue;
    ScopedTimer timer(*moduleTime_[m]);
    modules_[m]->beginStep(context);
  }
  stepEndStart_.clear();
  if (timeStep_ && anyActsAtStepEnd()) {
    stepEndStart_.assign(kDofPerNode * map_.graph.ownedCount(), 0.0);
    for (const auto& part : parts_)
      assembleStepEnd(evaluationContext(start_, part->elements), *part, stepEndStart_.data());
  }
}

bool StaticProblem::anyActsAtStepEnd() const {
  return std::any_of(modules_.begin(), modules_.end(), [this](const auto& m) {
    return active(*m) && m->actsAtStepEnd();
  });
}

double StaticProblem::velocityFactor() const {
  return timeStep_ ? timeStep_->gamma() / (timeStep_->beta() * timeStep_->dt) : 0.0;
}

EvaluationContext StaticProblem::evaluationContext(const Configuration& trial,
                                                   const std::vector<int>& elements) const {
  return {model_, trial, environment_, elements, moduleLoadFactor_, velocityFactor(),
          stepTime(), stiffnessDamping_};
}

namespace {

// Where a step-end module (PhysicsModule::actsAtStepEnd) puts its contributions during a time
// step's evaluation: into the evaluation's F and K like any module's, its tangent weighted by
// 1 / (1 + alpha) so that, once addInertia has scaled K by (1 + alpha), K_S counts once (the
// tangent of R - alpha (S(x_n+1) - S(x_n)) with S in F); and S alone into `part`. A separate
// Jacobian for K_S cost two passes over all of the Jacobian's values per evaluation, for the few
// blocks of the nodes in contact.
class StepEndSink : public ContributionSink {
 public:
  StepEndSink(ContributionSink& evaluation, Assembler& part, double tangentWeight)
      : evaluation_(evaluation), part_(part), weight_(tangentWeight) {}
  void addPair(int nodeA, int nodeB, const Vector12d& residual, const Matrix12d* tangent) override {
    part_.addPair(nodeA, nodeB, residual, nullptr);
    if (!tangent) return evaluation_.addPair(nodeA, nodeB, residual, nullptr);
    const Matrix12d weighted = weight_ * *tangent;
    evaluation_.addPair(nodeA, nodeB, residual, &weighted);
  }
  void addNode(int node, const Vector6d& residual, const Matrix6d* tangent) override {
    part_.addNode(node, residual, nullptr);
    if (!tangent) return evaluation_.addNode(node, residual, nullptr);
    const Matrix6d weighted = weight_ * *tangent;
    evaluation_.addNode(node, residual, &weighted);
  }
  bool wantsTangent() const override { return evaluation_.wantsTangent(); }
  void addRoundOff(int node, double force) override { evaluation_.addRoundOff(node, force); }
  void addNodeMass(int node, const Eigen::Matrix3d& mass) override { evaluation_.addNodeMass(node, mass); }

 private:
  ContributionSink& evaluation_;
  Assembler& part_;
  double weight_;
};

}  // namespace

void StaticProblem::assembleStepEnd(const EvaluationContext& context, Part& part,
                                    double* residual) {
  part.stepEnd.start(residual, nullptr, nullptr);
  for (size_t m = 0; m < modules_.size(); ++m) {
    if (!active(*modules_[m]) || !modules_[m]->actsAtStepEnd()) continue;
    ScopedTimer timer(*moduleTime_[m]);
    modules_[m]->addContributions(context, part.stepEnd);
  }
}

EvaluationContext StaticProblem::startContext(const ParallelRanges* parallel) const {
  return {model_, start_, environment_, localElements_, moduleLoadFactor_,
          0.0, stepTime(), stiffnessDamping_, parallel};
}

void StaticProblem::correctPrediction(std::vector<double>& predictor) const {
  const EvaluationContext context = startContext(nullptr);
  for (const auto& module : modules_)
    if (active(*module)) module->correctPrediction(context, predictor);
}

std::vector<double> StaticProblem::initialIncrement(const std::vector<double>* predictor,
                                                    bool predictPrescribed) const {
  std::vector<double> x(kDofPerNode * map_.graph.ownedCount(), 0.0);
  if (!predictor) return x;
  for (int r = 0; r < map_.graph.ownedCount(); ++r)
    for (int i = 0; i < 6; ++i) x[6 * r + i] = (*predictor)[6 * map_.graph.ownedNodes[r] + i];
  if (predictPrescribed) return x;
  for (const NodalConstraint& c : constraints_) {
    const int r = map_.ownedIndex[c.node];
    if (r < 0) continue;
    for (int i = 0; i < 6; ++i)
      if (c.prescribed[i]) x[6 * r + i] = c.increment[i];
  }
  return x;
}

void StaticProblem::startDisplacement(double* owned) const {
  // The owned nodes are one ascending run (BlockGraph): their rotations from the reference at once.
  const int count = map_.graph.ownedCount();
  if (count == 0) return;
  const int first = static_cast<int>(map_.graph.ownedNodes[0]);
  std::vector<Eigen::Vector3d>& turned = startRotations_;
  turned.resize(count);
  rotationVectorsBetween(count, start_.rotation.data() + first,
                         model_.referenceRotation.data() + first, turned.data());
  for (int r = 0; r < count; ++r) {
    const int n = first + r;
    Eigen::Map<Vector6d> d(owned + 6 * r);
    d.head<3>() = start_.position[n] - model_.referencePosition[n];
    d.tail<3>() = turned[r];
  }
}

Configuration StaticProblem::applyIncrement(const std::vector<double>& increment) const {
  Configuration c;
  applyIncrement(increment, c);
  return c;
}

void StaticProblem::applyIncrement(const std::vector<double>& increment, Configuration& c) const {
  c = start_;  // into c's own storage when it has the size already
  for (int n = 0; n < model_.nodeCount(); ++n) {
    const Eigen::Map<const Vector6d> d(increment.data() + 6 * n);
    c.position[n] += d.head<3>();
    c.rotation[n] = (rotationQuaternion(d.tail<3>()) * start_.rotation[n]).normalized();
  }
}

void StaticProblem::gather(const Configuration& trial, Part& part, double* residual,
                           double* jacobian, double* stepEndResidual) {
  const EvaluationContext context = evaluationContext(trial, part.elements);
  part.assembler.start(residual, jacobian, &rotationTangent_);
  if (stepEndResidual) part.stepEnd.start(stepEndResidual, nullptr, nullptr);
  StepEndSink stepEnd(part.assembler, part.stepEnd,
                      timeStep_ ? 1 / (1 + timeStep_->alpha) : 1.0);
  // The element-wise modules a chunk of elements at a time, each element's contributions summed
  // (element_sums.h); their times are summed over the chunks, one call per evaluation.
  auto chunked = [&](const PhysicsModule& m) {
    return m.elementWise() && !(stepEndResidual && m.actsAtStepEnd());
  };
  std::vector<std::uint64_t>& ticks = part.moduleTicks;
  ticks.assign(modules_.size(), 0);
  for (size_t first = 0; first < part.elements.size(); first += ElementSums::kCapacity) {
    const size_t count = std::min<size_t>(ElementSums::kCapacity, part.elements.size() - first);
    part.chunk.assign(part.elements.begin() + first, part.elements.begin() + first + count);
    const EvaluationContext chunkContext = evaluationContext(trial, part.chunk);
    part.sums.begin(model_, part.chunk.data(), static_cast<int>(count));
    // One clock reading between two modules ends the one and starts the next.
    std::uint64_t last = TickClock::now();
    for (size_t m = 0; m < modules_.size(); ++m) {
      if (!active(*modules_[m]) || !chunked(*modules_[m])) continue;
      part.sums.nextModule();
      modules_[m]->addContributions(chunkContext, part.sums);
      const std::uint64_t now = TickClock::now();
      ticks[m] += now - last;
      last = now;
    }
    part.sums.flush();
  }
  for (size_t m = 0; m < modules_.size(); ++m) {
    if (!active(*modules_[m])) continue;
    if (chunked(*modules_[m])) {
      part.times[m]->ticks += ticks[m];
      ++part.times[m]->calls;
      continue;
    }
    ScopedTimer timer(*part.times[m]);
    const bool atStepEnd = stepEndResidual && modules_[m]->actsAtStepEnd();
    modules_[m]->addContributions(context, atStepEnd ? static_cast<ContributionSink&>(stepEnd)
                                                     : part.assembler);
  }
  addNodalLoads(trial, part.assembler);
  part.assembler.finish();
}

void StaticProblem::assemble(const Configuration& trial, double* residual, double* jacobian,
                             double* stepEndResidual) {
  // The second part on the worker thread while this one gathers the first. Both write into the
  // same outputs, each its own rows.
  struct Arguments {
    const Configuration& trial;
    double *residual, *jacobian, *stepEndResidual;
  } arguments{trial, residual, jacobian, stepEndResidual};
  // Two pointers: small enough for std::function to hold without allocating.
  const std::function<void()> second = [this, &arguments] {
    Part& part = *parts_[1];
    gather(arguments.trial, part, arguments.residual, arguments.jacobian, arguments.stepEndResidual);
  };
  if (worker_) worker_->start(second);
  // The worker reads `trial` and the outputs and must be waited for even when this throws.
  std::exception_ptr error;
  try {
    gather(trial, *parts_[0], residual, jacobian, stepEndResidual);
  } catch (...) {
    error = std::current_exception();
  }
  // The first part's failure wins, and then the second's work is of no use.
  try {
    if (worker_ && error)
      worker_->cancel();
    else if (worker_)
      worker_->finish();
  } catch (...) {
    error = std::current_exception();
  }
  if (worker_) {
    // The second part's module times join the first's (its calls are the same evaluations).
    for (size_t m = 0; m < modules_.size(); ++m) {
      moduleTime_[m]->seconds += parts_[1]->ownTimes[m].seconds;
      moduleTime_[m]->ticks += parts_[1]->ownTimes[m].ticks;
      parts_[1]->ownTimes[m] = {};
    }
  }
  if (error) std::rethrow_exception(error);
  // Mass-proportional damping is linear in the increments (velocities from Newmark): no T.
  if (massDamping_ > 0)
    addMassTimes(trial.velocity, massDamping_, massDamping_ * velocityFactor(), residual, jacobian);
}

void StaticProblem::addNodalLoads(const Configuration& trial, Assembler& assembler) {
  // Nodal loads: the residual carries -F_ext. A follower load turns with the node,
  // F = R R_ref^-1 F0, whose derivative with respect to a spin w is -~F w; the residual's is +~F.
  for (const NodalLoad& load : loads_) {
    Vector6d r;
    Matrix6d K = Matrix6d::Zero();
    if (load.follower) {
      const Eigen::Quaterniond turn = trial.rotation[load.node] * model_.referenceRotation[load.node].inverse();
      const Eigen::Vector3d f = turn * load.force, m = turn * load.moment;
      r.head<3>() = -f;  // not r << -f, -m: GCC 12 then warns of AVX loads Eigen never makes
      r.tail<3>() = -m;
      K.block<3, 3>(0, 3) = skew(f);
      K.block<3, 3>(3, 3) = skew(m);
    } else {
      r.head<3>() = -load.force;
      r.tail<3>() = -load.moment;
    }
    assembler.addNode(load.node, r, load.follower ? &K : nullptr);
  }
}

void StaticProblem::newmark(const Vector6d& d, const Vector6d& v0, const Vector6d& a0, Vector6d& v,
                            Vector6d& a) const {
  const double dt = timeStep_->dt, beta = timeStep_->beta(), gamma = timeStep_->gamma();
  a = (d - dt * v0 - dt * dt * (0.5 - beta) * a0) / (beta * dt * dt);
  v = v0 + dt * ((1 - gamma) * a0 + gamma * a);
}

void StaticProblem::newmarkRates(const std::vector<double>& increment, Configuration& end) const {
  for (int n = 0; n < model_.nodeCount(); ++n)
    newmark(Eigen::Map<const Vector6d>(increment.data() + 6 * n), start_.velocity[n],
            start_.acceleration[n], end.velocity[n], end.acceleration[n]);
}

void StaticProblem::refreshElements() {
  localElements_.clear();
  allElements_.clear();
  for (int e : map_.localElements)
    if (model_.elements[e].active) localElements_.push_back(e);
  // Each part's: those touching one of its rows (an element across the parts' boundary is in both,
  // each adding to its own rows).
  for (const auto& part : parts_) {
    part->elements.clear();
    for (int e : localElements_)
      for (int node : model_.elements[e].node) {
        const int r = map_.ownedIndex[node];
        if (r >= part->assembler.firstRow() && r < part->assembler.endRow()) {
          part->elements.push_back(e);
          break;
        }
      }
  }
  for (int e = 0; e < model_.elementCount(); ++e)
    if (model_.elements[e].active) allElements_.push_back(e);
  setMass(consistentMass_);
}

void StaticProblem::setDynamics(bool consistentMass, double a0, double a1) {
  consistentMass_ = consistentMass;
  setMass(consistentMass);
  massDamping_ = a0;
  stiffnessDamping_ = a1;
}

void StaticProblem::setMass(bool consistent) {
  elementMass_ = elementMasses(model_, consistent);
  const BlockGraph& g = map_.graph;
  massRows_.assign(g.ownedCount(), MassRow());
  for (int r = 0; r < g.ownedCount(); ++r) {
    const int self = map_.blockOf(r, r);  // owned nodes come first in the overlap
    for (int k = 0; k < 6; ++k) massRows_[r].value[k] = g.valueIndex(r, k, self, k);
  }
  for (int e : localElements_) {
    const ElementMass& m = elementMass_[e];
    const BeamElement& element = model_.elements[e];
    for (int i = 0; i < 2; ++i) {
      const int node = element.node[i], other = element.node[1 - i];
      const int r = map_.ownedIndex[node];
      if (r < 0) continue;
      massRows_[r].diagonal += (Vector6d() << m.d, m.d, m.d, m.j, m.j, m.j).finished();
      if (m.c == 0) continue;
      MassCoupling coupling{other, m.c, {}};
      const int coupled = map_.blockOf(r, map_.overlapIndex[other]);
      for (int k = 0; k < 3; ++k) coupling.value[k] = g.valueIndex(r, k, coupled, k);
      massRows_[r].couplings.push_back(coupling);
    }
  }
}

void StaticProblem::addMassTimes(const std::vector<Vector6d>& rate, double scale,
                                 double tangentScale, double* residual, double* jacobian) const {
  for (int r = 0; r < map_.graph.ownedCount(); ++r) {
    const MassRow& m = massRows_[r];
    const int node = static_cast<int>(map_.graph.ownedNodes[r]);
    Eigen::Map<Vector6d> row(residual + 6 * r);
    row += scale * m.diagonal.cwiseProduct(rate[node]);
    for (const MassCoupling& c : m.couplings) row.head<3>() += (scale * c.c) * rate[c.node].head<3>();
    if (!jacobian) continue;
    for (int k = 0; k < 6; ++k) jacobian[m.value[k]] += tangentScale * m.diagonal[k];
    for (const MassCoupling& c : m.couplings)
      for (int k = 0; k < 3; ++k) jacobian[c.value[k]] += tangentScale * c.c;
  }
}

void StaticProblem::addInertia(double* residual, double* jacobian) const {
  const BlockGraph& g = map_.graph;
  const double alpha = timeStep_->alpha;
  const double massFactor = 1.0 / (timeStep_->beta() * timeStep_->dt * timeStep_->dt);
  for (int i = 0; i < kDofPerNode * g.ownedCount(); ++i)
    residual[i] = (1 + alpha) * residual[i] - alpha * timeStep_->previousForce[i];
  if (jacobian)
    for (int i = 0; i < 36 * g.blockCount(); ++i) jacobian[i] *= 1 + alpha;
  addMassTimes(trial_.acceleration, 1.0, massFactor, residual, jacobian);
  // Modules' added mass (hydrodynamics), a full 3x3 block on the translations of a node.
  for (int r = 0; r < g.ownedCount(); ++r) {
    const Eigen::Matrix3d* added = partOf(r).assembler.addedMass(r);
    if (!added) continue;
    const int n = static_cast<int>(g.ownedNodes[r]);
    Eigen::Map<Eigen::Vector3d>(residual + 6 * r) += *added * trial_.acceleration[n].head<3>();
    if (!jacobian) continue;
    // (i, j) of the row's own block: its point row i is contiguous from (i, i) on either side.
    const std::array<int, 6>& diagonal = massRows_[r].value;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) jacobian[diagonal[i] + (j - i)] += massFactor * (*added)(i, j);
  }
}

std::vector<Vector6d> StaticProblem::accelerations(
    const std::vector<double>& force, const std::vector<std::array<bool, 6>>& prescribed) const {
  // Jacobi iterations on M a = -F: exact in one sweep for a lumped M; the consistent one has
  // diagonal dominance 2 (c = d / 2 on at most two neighbours), so each sweep gains a factor 2:
  // 60 sweeps reach round-off. The whole model on every rank: the same answer everywhere.
  const int nodes = model_.nodeCount();
  std::vector<Vector6d> diagonal(nodes, Vector6d::Zero()), a(nodes, Vector6d::Zero());
  for (int e = 0; e < model_.elementCount(); ++e) {
    const ElementMass& m = elementMass_[e];
    for (int node : model_.elements[e].node)
      diagonal[node] += (Vector6d() << m.d, m.d, m.d, m.j, m.j, m.j).finished();
  }
  const bool coupled = std::any_of(elementMass_.begin(), elementMass_.end(),
                                   [](const ElementMass& m) { return m.c != 0; });
  for (int sweep = 0; sweep < (coupled ? 60 : 1); ++sweep) {
    std::vector<Vector6d> offDiagonal(nodes, Vector6d::Zero());
    for (int e = 0; e < model_.elementCount(); ++e)
      for (int i = 0; i < 2; ++i) {
        const int node = model_.elements[e].node[i], other = model_.elements[e].node[1 - i];
        offDiagonal[node].head<3>() += elementMass_[e].c * a[other].head<3>();
      }
    for (int n = 0; n < nodes; ++n)
      for (int i = 0; i < 6; ++i)
        a[n][i] = prescribed[n][i] || diagonal[n][i] <= 0
                      ? 0.0
                      : (-force[6 * n + i] - offDiagonal[n][i]) / diagonal[n][i];
  }
  return a;
}

std::vector<double> StaticProblem::force(const Configuration& configuration) {
  std::vector<double> residual(kDofPerNode * map_.graph.ownedCount());
  assemble(configuration, residual.data(), nullptr);
  return residual;
}

bool StaticProblem::evaluate(const double* x, double* residual, double* jacobian) {
  const BlockGraph& g = map_.graph;
  for (int i = 0; i < kDofPerNode * g.overlapCount(); ++i)
    if (!std::isfinite(x[i])) return false;
  for (int k = 0; k < g.overlapCount(); ++k) {
    const int n = static_cast<int>(g.overlapNodes[k]);
    const Eigen::Map<const Vector6d> d(x + 6 * k);
    trial_.position[n] = start_.position[n] + d.head<3>();
    trial_.rotation[n] = rotationQuaternion(d.tail<3>()) * start_.rotation[n];
    if (jacobian) rotationTangent_[k] = rotationTangent(d.tail<3>());
    if (timeStep_) newmark(d, start_.velocity[n], start_.acceleration[n], trial_.velocity[n],
                           trial_.acceleration[n]);
  }
  // A time step's step-end part S (and K_S) comes with the evaluation (StaticProblem::assemble).
  const bool stepEnd = timeStep_ && !stepEndStart_.empty();
  const int owned = kDofPerNode * g.ownedCount();
  if (stepEnd) stepEndResidual_.resize(owned);
  try {
    assemble(trial_, residual, jacobian, stepEnd ? stepEndResidual_.data() : nullptr);
  } catch (const std::domain_error&) {
    return false;  // an element left its range: the iterate is unusable
  }
  if (timeStep_) {
    lastIncrement_.assign(x, x + owned);  // owned nodes come first in the overlap
    lastForce_.assign(residual, residual + owned);
    addInertia(residual, jacobian);
    if (stepEnd) {  // R - alpha (S(x_n+1) - S(x_n)); its tangent is in place (StepEndSink)
      const double alpha = timeStep_->alpha;
      for (int i = 0; i < owned; ++i) residual[i] -= alpha * (stepEndResidual_[i] - stepEndStart_[i]);
    }
  }

  // Prescribed DOF: replace their equations by "increment = prescribed value".
  for (const NodalConstraint& c : constraints_) {
    const int r = map_.ownedIndex[c.node];
    if (r < 0) continue;
    const int self = map_.blockOf(r, map_.overlapIndex[c.node]);
    for (int i = 0; i < 6; ++i) {
      if (!c.prescribed[i]) continue;
      const int k = map_.overlapIndex[c.node];
      residual[6 * r + i] = x[6 * k + i] - c.increment[i];
      if (!jacobian) continue;
      for (int b = g.rowStart[r]; b < g.rowStart[r + 1]; ++b)
        for (int j = 0; j < 6; ++j) jacobian[g.valueIndex(r, i, b, j)] = 0.0;
      jacobian[g.valueIndex(r, i, self, i)] = 1.0;
    }
  }
  for (int i = 0; i < kDofPerNode * g.ownedCount(); ++i)
    if (!std::isfinite(residual[i])) return false;
  return true;
}

std::vector<double> StaticProblem::endForce(const std::vector<double>& solution,
                                            const Configuration& end) {
  // Collective: every rank must reuse, or every rank evaluate.
  const bool same = timeStep_ && solution == lastIncrement_;
  if (globalMax(same ? 0.0 : 1.0) == 0) return lastForce_;
  return force(end);
}

const std::vector<Vector6d>& StaticProblem::reactions(const Configuration& configuration,
                                                      const std::vector<double>* force) {
  // Into buffers kept from call to call (a dynamic stage asks at every step).
  std::vector<double>& residual = reactionResidual_;
  if (force) residual = *force;
  else residual = this->force(configuration);
  if (timeStep_) {  // what the support holds includes the inertia of its node
    addMassTimes(configuration.acceleration, 1.0, 0.0, residual.data(), nullptr);
    for (int r = 0; r < map_.graph.ownedCount(); ++r) {
      const Eigen::Matrix3d* added = partOf(r).assembler.addedMass(r);
      if (!added) continue;
      const int n = static_cast<int>(map_.graph.ownedNodes[r]);
      Eigen::Map<Eigen::Vector3d>(residual.data() + 6 * r) += *added * configuration.acceleration[n].head<3>();
    }
  }
  std::vector<double>& owned = reactionOwned_;
  owned.assign(residual.size(), 0.0);
  for (const NodalConstraint& c : constraints_) {
    const int r = map_.ownedIndex[c.node];
    if (r < 0) continue;
    for (int i = 0; i < 6; ++i)
      if (c.prescribed[i]) owned[6 * r + i] = residual[6 * r + i];
  }
  std::vector<double> gathered;
  if (mpiRunning()) gathered = allGather(owned);
  const std::vector<double>& all = mpiRunning() ? gathered : owned;  // one rank owns every node
  reactions_.resize(model_.nodeCount());
  for (int n = 0; n < model_.nodeCount(); ++n)
    reactions_[n] = Eigen::Map<const Vector6d>(all.data() + 6 * n);
  return reactions_;
}

std::string StaticProblem::missedPrescribed(const std::vector<double>& increment) const {
  // Newton's first full step meets these linear equations to round-off, ~1e-16 of the increment.
  constexpr double kRelative = 1e-8, kAbsolute = 1e-10;  // m or rad
  std::string reason;
  for (const NodalConstraint& c : constraints_)
    for (int i = 0; i < 6 && reason.empty(); ++i) {
      if (!c.prescribed[i]) continue;
      const double reached = increment[6 * c.node + i], wanted = c.increment[i];
      if (std::abs(reached - wanted) <= kRelative * std::abs(wanted) + kAbsolute) continue;
      std::ostringstream s;
      s << "node " << c.node << " DOF " << i << " moved " << reached << " of its prescribed "
        << wanted << " (" << (i < 3 ? "m" : "rad") << ")";
      reason = s.str();
    }
  // Every rank must take the same decision.
  const bool missedSomewhere = globalMax(reason.empty() ? 0.0 : 1.0) > 0;
  if (missedSomewhere && reason.empty()) reason = "a prescribed DOF on another rank missed its value";
  return reason;
}

std::string StaticProblem::checkConverged(const Configuration& configuration) const {
  const EvaluationContext context{model_, configuration, environment_, localElements_,
                                  moduleLoadFactor_};
  std::string reason;
  for (const auto& module : modules_)
    if (reason.empty() && active(*module)) reason = module->checkConverged(context);
  // Every rank must take the same decision.
  const bool rejectedSomewhere = globalMax(reason.empty() ? 0.0 : 1.0) > 0;
  if (rejectedSomewhere && reason.empty()) reason = "a module on another rank rejected the state";
  return reason;
}

void StaticProblem::commit(const Configuration& configuration) {
  const EvaluationContext context{model_, configuration, environment_, allElements_,
                                  moduleLoadFactor_};
  for (const auto& module : modules_)
    if (active(*module)) module->commit(context);
}

void StaticProblem::addSummary(const Configuration& configuration,
                               const std::vector<Vector6d>& reactions,
                               SummaryLines& lines) const {
  const EvaluationContext context{model_, configuration, environment_, allElements_,
                                  moduleLoadFactor_};
  for (const auto& module : modules_)
    if (active(*module)) module->addSummary(context, reactions, lines);
}

ElementResults StaticProblem::elementResults(const Configuration& configuration) const {
  ElementResults results;
  elementResults(configuration, results);
  return results;
}

void StaticProblem::elementResults(const Configuration& configuration,
                                   ElementResults& results) const {
  const EvaluationContext context{model_, configuration, environment_, allElements_,
                                  moduleLoadFactor_};
  // Room for every module's columns (the beam's six and two more): grown from empty, the three
  // vectors took a dozen allocations per time step.
  constexpr size_t kColumns = 16;
  results.names.reserve(kColumns);
  results.units.reserve(kColumns);
  results.values.reserve(kColumns);
  results.refill();
  for (const auto& module : modules_)
    if (active(*module)) module->addElementResults(context, results);
  results.finish();
}

}  // namespace pipelay
