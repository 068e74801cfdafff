// One load step of a static stage, or one HHT-alpha time step of a dynamic stage, as a nonlinear
// problem for the solver: the unknowns are the increments d = [du, dtheta] of every node from the
// step's start configuration. Prescribed DOF get the row "increment = prescribed value"; the rest
// is the assembled residual of the modules and the nodal loads, and in a time step
//   R = M a_n+1 + (1 + alpha) F(x_n+1, v_n+1) - alpha F(x_n, v_n)          (formulation.md §7)
// (the forces of modules that act at the step's end, contact, enter as F(x_n+1) instead:
// R - alpha (S(x_n+1) - S(x_n)) for their part S; PhysicsModule::actsAtStepEnd)
// with Newmark's a_n+1 = (d - dt v_n - dt^2 (1/2 - beta) a_n) / (beta dt^2) and
// v_n+1 = v_n + dt ((1 - gamma) a_n + gamma a_n+1), beta = (1 - alpha)^2 / 4, gamma = 1/2 - alpha.
// Rotations: the same update on the incremental rotation vector dtheta (R_n+1 = exp(dtheta) R_n)
// and the spatial angular velocity; with the isotropic lumped rotary inertia used here the
// gyroscopic term omega x J omega vanishes (see lumpedMass()).
#pragma once

#include <algorithm>
#include <array>
#include <memory>
#include <vector>

#include "assembly/assembler.h"
#include "assembly/dof_map.h"
#include "assembly/element_sums.h"
#include "assembly/worker_thread.h"
#include "environment.h"
#include "model/configuration.h"
#include "module.h"
#include "solver/nonlinear_problem.h"
#include "timing/timers.h"

namespace pipelay {

// Which DOF of a node the step prescribes, and the increment they get.
struct NodalConstraint {
  int node = 0;
  std::array<bool, 6> prescribed{};
  Vector6d increment = Vector6d::Zero();
};

// A nodal force and moment at its current (ramped) value.
struct NodalLoad {
  int node = 0;
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  bool follower = false;  // given in the node's reference triad; turns with the node
};

// The HHT-alpha data of one time step.
struct TimeStep {
  double dt = 0, alpha = 0;
  double beta() const { return 0.25 * (1 - alpha) * (1 - alpha); }
  double gamma() const { return 0.5 - alpha; }
  double time = 0;                    // t_n+1
  std::vector<double> previousForce;  // F(x_n, v_n) on the owned rows, 6 per owned node
};

// The pipe's mass matrix, element by element: on the translations of an element's two nodes
// [[d I, c I], [c I, d I]], with d = m L / 2, c = 0 lumped and d = m L / 3, c = m L / 6 consistent
// (linear interpolation of the velocity; m the wall's and contents' mass per metre); on each end's
// rotations j I, j = rho I L / 2, the wall's inertia about a diameter taken about every axis
// (isotropic and lumped either way: no gyroscopic term; the torsional inertia, twice that,
// matters little for a laid pipe). Constant: translations are global, and an isotropic rotary
// inertia does not turn with the triads.
struct ElementMass {
  double d = 0, c = 0, j = 0;
};
std::vector<ElementMass> elementMasses(const Model& model, bool consistent);
// The lumped mass per node, [m m m j j j].
std::vector<Vector6d> lumpedMass(const Model& model);

// With threads = 2 an evaluation is gathered in two parts at the same time, one on a worker thread:
// each part owns half of the rows (nodes) and evaluates every module on the elements touching them
// (the one element across the boundary in both), into the same residual and Jacobian, each part
// its own rows. A row receives its contributions in the same order either way (module by module,
// element by element), and the force scale is summed row by row, so the results do not depend on
// the number of threads, bit for bit.
class StaticProblem : public NonlinearProblem {
 public:
  StaticProblem(const Model& model, const Environment& environment,
                const std::vector<std::unique_ptr<PhysicsModule>>& modules, const DofMap& map,
                Timers& timers, int threads = 1);

  const BlockGraph& graph() const override { return map_.graph; }
  bool evaluate(const double* x, double* residual, double* jacobianValues) override;
  ResidualScale residualScale() const override;
  // Displacement and rotation vector of every owned node at the step's start, from the reference.
  void startDisplacement(double* owned) const override;

  // The step to solve next: from `start`, modules' loads at `moduleLoadFactor`. Lets every module
  // prepare the step (PhysicsModule::beginStep); call setTimeStep first.
  void setStep(const Configuration& start, double moduleLoadFactor,
               std::vector<NodalConstraint> constraints, std::vector<NodalLoad> loads);
  // Makes the next steps time steps (null: static steps). The step's start configuration carries
  // the velocities and accelerations at t_n.
  void setTimeStep(const TimeStep* step) { timeStep_ = step; }
  // The mass matrix and Rayleigh damping C = a0 M + a1 K of the dynamic stage to come. The damping
  // joins F (it acts at the trial velocities; statics has none).
  void setDynamics(bool consistentMass, double a0, double a1);
  // Accelerations with M a = -F on the DOF not prescribed (zero on those), F: 6 per global node.
  std::vector<Vector6d> accelerations(const std::vector<double>& force,
                                      const std::vector<std::array<bool, 6>>& prescribed) const;
  // Velocities and accelerations at the end of a time step, for the given increment (6 per global
  // node), by Newmark.
  void newmarkRates(const std::vector<double>& increment, Configuration& end) const;
  // F = F_int - F_ext (modules and nodal loads, no inertia) on the owned rows at a configuration.
  std::vector<double> force(const Configuration& configuration);
  // F at the end of a time step: the last evaluation's F when that evaluation was at `solution`
  // (the solver's final iterate, owned rows; the solver's last evaluation is its convergence
  // check there), otherwise force(end). Saves one evaluation per step.
  std::vector<double> endForce(const std::vector<double>& solution, const Configuration& end);
  // The initial iterate of the step (owned rows): the predictor (6 per global node) with the
  // prescribed increments in place. Without a predictor, zero everywhere, prescribed DOF included:
  // Newton's first iteration from the start then solves the tangent problem, whose solution
  // spreads a prescribed motion over the structure (a linear predictor, for where moving only the
  // prescribed DOF strains the elements next to them too much: see StageRunner::runStatic).
  // predictPrescribed: the prescribed DOF keep the predictor's values too (their equations,
  // "increment = prescribed value", are linear: Newton's first iteration meets them exactly).
  std::vector<double> initialIncrement(const std::vector<double>* predictor,
                                       bool predictPrescribed = false) const;
  // The modules' corrections of a predictor (6 per global node) from the step's start
  // (PhysicsModule::correctPrediction); after setStep.
  void correctPrediction(std::vector<double>& predictor) const;
  // Why a converged state is not acceptable, from every module (empty when it is). Collective.
  std::string checkConverged(const Configuration& configuration) const;
  // Why a converged increment (6 values per global node) is not acceptable: a prescribed DOF it
  // misses (empty when none). The residual measures the prescribed rows, x_p - prescribed value,
  // in metres and radians against a limit in newtons: a line search that barely left its start
  // could pass it with a support's displacement not made at all. Collective.
  std::string missedPrescribed(const std::vector<double>& increment) const;
  // start (+) increment for every node; increment holds 6 values per global node.
  Configuration applyIncrement(const std::vector<double>& increment) const;
  void applyIncrement(const std::vector<double>& increment, Configuration& into) const;
  // Support reactions (force, moment) per global node at a configuration: the residual of the
  // equations of the prescribed DOF, zero elsewhere. Collective. Valid until the next call.
  // `force`: F at that configuration when the caller has it (owned rows).
  const std::vector<Vector6d>& reactions(const Configuration& configuration,
                                         const std::vector<double>* force = nullptr);
  // Lets every module's history move on to an accepted configuration.
  void commit(const Configuration& configuration);
  // Every module's summary figures at a configuration.
  void addSummary(const Configuration& configuration, const std::vector<Vector6d>& reactions,
                  SummaryLines& lines) const;
  // Modules (by name) that sit out the steps to come; the others act. Their history stays.
  void setInactiveModules(std::vector<std::string> names) { inactive_ = std::move(names); }
  bool active(const PhysicsModule& module) const {
    return std::find(inactive_.begin(), inactive_.end(), module.name()) == inactive_.end();
  }
  // After elements were released (or their rest lengths changed): the element lists and the mass.
  void refreshElements();
  // Every module's result columns at a configuration (full model, no partition); the second
  // refills `results` (ElementResults::refill), keeping the storage of the columns it had.
  ElementResults elementResults(const Configuration& configuration) const;
  void elementResults(const Configuration& configuration, ElementResults& results) const;

 private:
  // One of the parts an evaluation is gathered in (see the class comment): a range of owned rows,
  // the elements touching them, the assemblers of F and of the step-end part S for those rows, and
  // the module timers it adds to.
  struct Part {
    Part(const DofMap& map, int firstRow, int endRow)
        : assembler(map, firstRow, endRow), stepEnd(map, firstRow, endRow), sums(assembler) {}
    Assembler assembler, stepEnd;
    ElementSums sums;  // the element-wise modules' contributions, into `assembler`
    std::vector<int> elements;
    std::vector<int> chunk;             // gather's scratch: the elements of one ElementSums chunk
    std::vector<std::uint64_t> moduleTicks;  // and each module's time over the chunks (TickClock)
    std::vector<Timers::Entry*> times;  // per module
    std::vector<Timers::Entry> ownTimes;  // the worker's part: where `times` point
  };
  const Part& partOf(int row) const;
  // F (and K when jacobian is not null) at `trial` into the owned rows; with stepEndResidual (in
  // a time step), the step-end modules' part S of F also into stepEndResidual, from the same
  // single evaluation of those modules, and their K_S weighted for addInertia (StepEndSink).
  void assemble(const Configuration& trial, double* residual, double* jacobian,
                double* stepEndResidual = nullptr);
  // One part of assemble(), into its rows of the outputs.
  void gather(const Configuration& trial, Part& part, double* residual, double* jacobian,
              double* stepEndResidual);
  void addNodalLoads(const Configuration& trial, Assembler& assembler);
  // What the modules are evaluated at in a step: `trial`, the given elements, the step's time and
  // load factor, and in a time step Newmark's velocity factor.
  EvaluationContext evaluationContext(const Configuration& trial, const std::vector<int>& elements) const;
  // The step's start, as beginStep and correctPrediction see it (loops on `parallel` when given).
  EvaluationContext startContext(const ParallelRanges* parallel) const;
  double velocityFactor() const;  // gamma / (beta dt) in a time step, else 0
  // The part S of F of the modules that act at a time step's end (PhysicsModule::actsAtStepEnd),
  // a part's rows of it into `residual` (owned rows).
  void assembleStepEnd(const EvaluationContext& context, Part& part, double* residual);
  bool anyActsAtStepEnd() const;
  // Adds the HHT terms to an assembled F and K: (1 + alpha) F - alpha F_n + M a, and the tangent
  // (1 + alpha) K + M / (beta dt^2).
  void addInertia(double* residual, double* jacobian) const;
  // elementMass_ and massRows_ for a lumped or consistent mass (after the elements changed too).
  void setMass(bool consistent);
  // Adds scale * M r to the owned rows of residual and tangentScale * M to the jacobian (when not
  // null), r: a rate per global node (velocities or accelerations). Without the T(theta) column
  // map: Newmark's rates are linear in the increments themselves.
  void addMassTimes(const std::vector<Vector6d>& rate, double scale, double tangentScale,
                    double* residual, double* jacobian) const;
  // Newmark's acceleration and velocity at t_n+1 of one node from its increment d.
  void newmark(const Vector6d& d, const Vector6d& v0, const Vector6d& a0, Vector6d& v,
               Vector6d& a) const;
  // The time the step solves for: t_n+1 of a time step, the start's time otherwise.
  double stepTime() const { return timeStep_ ? timeStep_->time : start_.time; }

  const Model& model_;
  const Environment& environment_;
  const std::vector<std::unique_ptr<PhysicsModule>>& modules_;
  const DofMap& map_;
  // The thread the second part runs on (null: one part, on the caller's).
  std::unique_ptr<WorkerThread> worker_;
  std::unique_ptr<WorkerRanges> ranges_;  // the modules' loops on it (beginStep)
  std::vector<std::unique_ptr<Part>> parts_;  // one, or two with a worker
  std::vector<Timers::Entry*> moduleTime_;    // per module: "module <name>"
  std::vector<double> reactionResidual_, reactionOwned_;  // reactions()' buffers
  std::vector<Vector6d> reactions_;                       // and its result

  Configuration start_, trial_;
  double moduleLoadFactor_ = 1.0;
  std::vector<NodalConstraint> constraints_;
  std::vector<NodalLoad> loads_;
  std::vector<Eigen::Matrix3d> rotationTangent_;  // per overlap node
  mutable std::vector<Eigen::Vector3d> startRotations_;  // startDisplacement's, per owned node
  // The active elements (BeamElement::active): this rank's, and all of them (results, commits and
  // summaries see the whole model).
  std::vector<int> localElements_, allElements_;
  const TimeStep* timeStep_ = nullptr;
  std::vector<ElementMass> elementMass_;
  // elementMass_ gathered by owned row (setMass): the diagonal [m m m j j j] of the row's node
  // over its active elements, and for a consistent mass each element's coupling c to the other
  // node; with the Jacobian value indices these add to. addMassTimes and the added mass in
  // addInertia, called in every evaluation, then run down the rows without looking up a block.
  struct MassCoupling {
    int node = 0;  // the other node (global)
    double c = 0;
    std::array<int, 3> value{};  // Jacobian values of (row k, other node's k), k = 0..2
  };
  struct MassRow {
    Vector6d diagonal = Vector6d::Zero();
    std::array<int, 6> value{};  // Jacobian values of (k, k) in the row's own block
    std::vector<MassCoupling> couplings;
  };
  std::vector<MassRow> massRows_;
  bool consistentMass_ = false;
  std::vector<std::string> inactive_;
  double massDamping_ = 0, stiffnessDamping_ = 0;  // Rayleigh's a0 (1/s), a1 (s)
  // The last evaluation in a time step: its increment and F (owned rows).
  std::vector<double> lastIncrement_, lastForce_;
  std::vector<double> stepEndStart_;  // S(x_n): the step-end part of F at the step's start
  std::vector<double> stepEndResidual_;  // S of the last evaluation
};

}  // namespace pipelay
