// The one interface every physical effect implements. A module adds, element by element, its part
// of the residual R = F_internal - F_external and of the tangent dR/dd. Tangents are taken with
// respect to [du, d(spin)] per node: translations additively, rotations as a small spin w applied
// to the nodal triad (T <- exp(~w) T). The assembly layer converts to whatever variables the solver
// iterates on, so modules never see the solver.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "environment.h"
#include "lanes.h"
#include "model/configuration.h"
#include "model/model.h"

namespace pipelay {

using Vector12d = Eigen::Matrix<double, 12, 1>;
// Row-major: the assembly adds a tangent's rows straight into the Jacobian's (Tpetra's CSR rows),
// six contiguous values at a time.
using Matrix12d = Eigen::Matrix<double, 12, 12, Eigen::RowMajor>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
// Eight of them, one per lane (lanes.h): what the kernels that evaluate eight elements at once
// hand to ContributionSink::addPairs.
using Vector12Lanes = Eigen::Matrix<Lanes, 12, 1>;
using Matrix12Lanes = Eigen::Matrix<Lanes, 12, 12, Eigen::RowMajor>;

// Where modules put their contributions: the global residual and tangent (assembly.h implements it).
class ContributionSink {
 public:
  virtual ~ContributionSink() = default;
  // A two-node contribution ordered [u_a, w_a, u_b, w_b]; tangent may be null (residual only).
  virtual void addPair(int nodeA, int nodeB, const Vector12d& residual, const Matrix12d* tangent) = 0;
  // count (up to Lanes::kCount) of them at once, as the kernels that evaluate eight elements at a
  // time leave them (lanes.h): contribution l in lane l of residual[0..11] and, unless null, of
  // tangent[0..143] (row-major). By default each is unpacked and added by addPair.
  virtual void addPairs(int count, const int* nodeA, const int* nodeB, const Lanes* residual,
                        const Lanes* tangent) {
    Vector12d r[Lanes::kCount];
    Matrix12d t[Lanes::kCount];
    unpackPairs(count, residual, tangent, r, t);
    for (int l = 0; l < count; ++l) addPair(nodeA[l], nodeB[l], r[l], tangent ? &t[l] : nullptr);
  }

  // Lane l of residual[0..11] into r[l] and, unless tangent is null, of tangent[0..143] into t[l],
  // for l < count.
  static void unpackPairs(int count, const Lanes* residual, const Lanes* tangent, Vector12d* r,
                          Matrix12d* t) {
    double* to[Lanes::kCount];
    for (int l = 0; l < count; ++l) to[l] = r[l].data();
    unpackLanes(residual, 12, count, to);
    if (!tangent) return;
    for (int l = 0; l < count; ++l) to[l] = t[l].data();
    unpackLanes(tangent, 144, count, to);
  }
  // A one-node contribution ordered [u, w].
  virtual void addNode(int node, const Vector6d& residual, const Matrix6d* tangent) = 0;
  // True when the caller wants tangents: modules may skip their computation otherwise.
  virtual bool wantsTangent() const = 0;
  // The smallest force a contribution at these nodes can resolve (round-off): Newton is not asked
  // to push the residual below it.
  virtual void addRoundOff(int node, double force) = 0;
  // Mass a module adds to a node's translations (hydrodynamic added mass), kg: in a time step it
  // joins the inertia M a and the tangent M / (beta dt^2); statics ignores it.
  virtual void addNodeMass(int node, const Eigen::Matrix3d& mass) = 0;
};

// Runs body(begin, end) over ranges that together cover [0, count), possibly on two threads at
// once (StaticProblem's worker): a body must write only what belongs to its own indices. For a
// module's per-step preparation (the sea at every node, beginStep), the part of a time step that
// is not an evaluation and would otherwise keep the second core idle.
class ParallelRanges {
 public:
  virtual ~ParallelRanges() = default;
  virtual void run(int count, const std::function<void(int begin, int end)>& body) const = 0;
};

// What a module is evaluated at.
struct EvaluationContext {
  const Model& model;
  const Configuration& configuration;
  const Environment& environment;
  // The elements whose contributions this rank assembles (those touching a node it owns).
  const std::vector<int>& elements;
  // Scales the module's external loads: ramps from 0 to 1 over the stage in which the load first
  // acts, 1 afterwards. Internal forces (the beam) ignore it.
  double loadFactor = 1.0;
  // How the nodal velocities change with the solver's unknowns: gamma / (beta dt) in an HHT time
  // step, 0 in statics. A velocity-dependent force f(x, v) adds its stiffness df/dx plus
  // velocityFactor * df/dv (its damping) to the tangent. Configuration::velocity is the trial one.
  double velocityFactor = 0.0;
  double time = 0.0;  // s, the time the state is at (a static stage's: where the last one left it)
  // Rayleigh's stiffness-proportional damping a1 (s) of a dynamic stage: a module with an elastic
  // stiffness (the beam) adds a1 K v for the deformation rate of its elements.
  double stiffnessDamping = 0.0;
  // Where a loop over nodes or elements may be split between threads (null: one thread). Set for
  // beginStep only: an evaluation is split into parts already, and its second part holds the
  // worker these ranges would run on (WorkerThread takes one task at a time).
  const ParallelRanges* parallel = nullptr;
};

// body(begin, end) over [0, count): on c.parallel's threads when it has them, else all at once.
inline void forRanges(const EvaluationContext& c, int count,
                      const std::function<void(int begin, int end)>& body) {
  if (c.parallel)
    c.parallel->run(count, body);
  else
    body(0, count);
}

// Per-element result columns a module reports (the beam's section forces, say); the output
// writers print every column of every module.
struct ElementResults {
  std::vector<std::string> names;                // column names, e.g. "wall tension"
  std::vector<std::string> units;                // SI units, e.g. "N"
  std::vector<std::vector<double>> values;       // values[column][element]
  // A column of `elements` zeros after those added so far, for the module to fill; its index.
  // Between refill() and finish() the columns are added again: one at the same place with the
  // same name keeps its storage, so that a dynamic stage refills its results at every step
  // without allocating.
  int addColumn(const char* name, const char* unit, int elements) {
    const size_t at = added_++;
    if (at < names.size() && names[at] == name && units[at] == unit) {
      values[at].assign(elements, 0.0);
    } else {
      names.resize(at);
      units.resize(at);
      values.resize(at);
      names.emplace_back(name);
      units.emplace_back(unit);
      values.emplace_back(elements, 0.0);
    }
    return static_cast<int>(at);
  }
  void refill() { added_ = 0; }
  // The columns not added again since refill() are dropped.
  void finish() {
    names.resize(added_);
    units.resize(added_);
    values.resize(added_);
  }

 private:
  size_t added_ = 0;
};

// One figure of a run's summary, printed as "label: value unit".
struct SummaryLine {
  std::string label;
  double value = 0;
  std::string unit;
};

// Figures in the order they are added (PhysicsModule::addSummary). The stage runner refills one at
// every accepted time step: clear() keeps the entries, and add() rewrites an entry's label or
// unit only where it differs from what it is given, so that a step's figures allocate nothing.
class SummaryLines {
 public:
  void clear() { size_ = 0; }
  // The figure "<prefix><label>: value unit".
  void add(std::string_view prefix, std::string_view label, double value, std::string_view unit) {
    if (size_ == lines_.size()) lines_.emplace_back();
    SummaryLine& line = lines_[size_++];
    const std::string_view current = line.label;
    if (current.size() != prefix.size() + label.size() || current.substr(0, prefix.size()) != prefix ||
        current.substr(prefix.size()) != label)
      line.label.assign(prefix).append(label);
    if (line.unit != unit) line.unit.assign(unit);
    line.value = value;
  }
  size_t size() const { return size_; }
  const SummaryLine& operator[](size_t i) const { return lines_[i]; }
  const SummaryLine* begin() const { return lines_.data(); }
  const SummaryLine* end() const { return lines_.data() + size_; }

 private:
  std::vector<SummaryLine> lines_;  // the first size_ are the figures
  size_t size_ = 0;
};

// A module's history for checkpoints: named arrays of doubles (restored bit for bit).
using ModuleState = std::map<std::string, std::vector<double>>;

class PhysicsModule {
 public:
  virtual ~PhysicsModule() = default;
  // The name the scene uses for this module (its key under `modules:`).
  virtual std::string name() const = 0;
  virtual void addContributions(const EvaluationContext& context, ContributionSink& sink) const = 0;
  // Whether the module's forces act at the end of a time step, F(x_n+1), instead of HHT's average
  // (1 + alpha) F(x_n+1) - alpha F(x_n). For forces that switch on and off (contact): the average
  // carries a contact force into the step after the node has left the seabed, which kicks it back
  // up; in the dynamic J-lay at dt = 0.05 s seabed nodes bounced 0.6 m high after 45 s.
  virtual bool actsAtStepEnd() const { return false; }
  // Whether its contributions are element by element: for each element of context.elements one
  // addPair of that element's nodes (in that order), computed from that element alone, besides
  // round-off and added mass at its nodes. The assembly may then run the module on a few
  // elements at a time and sum every such module's pair before it reaches the Jacobian
  // (assembly/element_sums.h). Its round-off and added mass go to the rows directly, in element
  // order: with one such module adding each (the beam, hydrodynamics), a row's totals do not
  // depend on how the elements were cut into chunks.
  virtual bool elementWise() const { return false; }
  // Called before the Newton iterations of a step, with the step's start configuration and the
  // time the step solves for: a module may prepare what stays fixed during the step (the sea at
  // that time, say). Evaluations at another time must not rely on it.
  virtual void beginStep(const EvaluationContext&) {}
  // A time step's first Newton iterate: the predicted increments (6 per node) from the step's
  // start, which a module may correct where it knows the motion better than the integrator's
  // extrapolation (the seabed: a node on it moves by at most its penetration along the normal).
  // Only the iterate moves, not the equations: the solution is the same, Newton gets there sooner.
  virtual void correctPrediction(const EvaluationContext& /*start*/,
                                 std::vector<double>& /*increment*/) const {}
  // Result columns for output; most modules report nothing.
  virtual void addElementResults(const EvaluationContext&, ElementResults&) const {}
  // Called on a converged state: why it lies outside what the module models faithfully (empty
  // when it does not). A non-empty answer rejects the step, which is then cut back.
  virtual std::string checkConverged(const EvaluationContext&) const { return {}; }
  // Called once a step is accepted (on every rank, with the whole configuration): history that
  // evolves with the solution (friction anchors, ...) moves on. A rejected step never calls it,
  // so its history stays as it was.
  virtual void commit(const EvaluationContext&) {}
  // The history commit() evolves, for a checkpoint (nothing for modules without history), and its
  // restoration; restoreState throws std::runtime_error saying what does not fit.
  virtual void saveState(ModuleState&) const {}
  virtual void restoreState(const ModuleState&) {}
  // Figures for the end-of-run summary; reactions: support reactions per node.
  virtual void addSummary(const EvaluationContext&, const std::vector<Vector6d>& /*reactions*/,
                          SummaryLines&) const {}
};

}  // namespace pipelay
