// NewtonSolver: NOX (Line Search Based, Newton direction) on a Thyra model evaluator over Tpetra,
// linear solves picked by name (Thyra's Belos and Amesos2 adapters, from a plugin, and our own
// banded solver).
// See nox_solver.h for the contract.
//
// Design notes
//  - Maps, the Jacobian graph (fillComplete once), the W matrix, the NOX group (and with it the
//    Thyra linear-op-with-solve), the status tests and both NOX solvers (full step, and the
//    backtracking fallback) are built once in the constructor. A solve only resets the solver to the
//    new initial guess, so direct solvers refactor numerically only (same W object every time).
//  - The BlockGraph value layout is Tpetra's local CSR layout (checked when the graph is built), so
//    problem.evaluate writes the Jacobian straight into W's local values. W stays fill-complete:
//    Tpetra lets the values of a fill-complete matrix with a static graph change in place through
//    its local matrix, and a resumeFill/fillComplete pair per evaluation only redid bookkeeping
//    (~10k instructions, 1 % of a 20-element time step).
//  - NOX's Thyra group asks for f and for W in separate model evaluations at the same iterate.
//    During full-step Newton the f evaluation already computes the Jacobian into W's values and the
//    following W evaluation at the same (bitwise) iterate has nothing left to do: one
//    problem.evaluate per Newton iteration. Safe because with a full step nothing applies W between
//    the residual evaluation at x_{k+1} and the Jacobian request at x_{k+1}. The backtracking
//    fallback, whose trial points would overwrite W needlessly, evaluates f and W separately.
//  - When the Newton step just computed already meets the relative-update tolerance, the iterate
//    it leads to is probably the converged one, whose Jacobian nobody uses: that residual
//    evaluation skips the Jacobian (TimedGroup::computeNewton). A solve that then does not converge
//    pays one evaluation more, for the Jacobian.
#include "solver/nox_solver.h"
#include "solver/parallel.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <NOX.H>
#include <NOX_Direction_Generic.H>
#include <NOX_Direction_UserDefinedFactory.H>
#include <NOX_Solver_Factory.H>
#include <NOX_StatusTest_Combo.H>
#include <NOX_StatusTest_FiniteValue.H>
#include <NOX_StatusTest_Generic.H>
#include <NOX_StatusTest_MaxIters.H>
#include <NOX_Thyra.H>
#include <Thyra_StateFuncModelEvaluatorBase.hpp>
#include <Teuchos_TimeMonitor.hpp>
#include <Thyra_TpetraThyraWrappers.hpp>
#include <Tpetra_Core.hpp>
#include <Tpetra_CrsMatrix.hpp>
#include <Tpetra_Import.hpp>
#include <Tpetra_Vector.hpp>

#include "plugins/plugin_library.h"
#include "solver/banded_solver.h"
#include "solver/cast_to.h"
#include "solver/jacobian_structure.h"
#include "solver/optional/optional_solvers.h"

namespace pipelay {

const std::vector<std::string>& linearSolverNames() {
  static const std::vector<std::string> names{"default", "banded", "klu2", "gmres"};
  return names;
}

namespace {

using Teuchos::RCP;
using Teuchos::rcp;
using solver_detail::Map;
using Matrix = Tpetra::CrsMatrix<double>;
using TVector = Tpetra::Vector<double>;
using LO = Map::local_ordinal_type;
using GO = Map::global_ordinal_type;
using NodeType = Map::node_type;
using Converter = Thyra::TpetraOperatorVectorExtraction<double, LO, GO, NodeType>;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The owned values of a NOX vector over Tpetra, read in place (valid while the vector lives). One
// cast per level, by type identity (castTo): Thyra's generic Tpetra extraction tries several types
// in turn and costs five times as much as dynamic casts, which cost ten times as much again; the
// few norms and copies per Newton iteration used to pay them many times over.
struct OwnedValues {
  const double* data;
  size_t size;
};
OwnedValues valuesOf(const TVector& v) {
  // On a host node the view aliases the vector's own storage: its pointer outlives the view.
  const auto view = v.getLocalViewHost(Tpetra::Access::ReadOnly);
  return {view.data(), view.extent(0)};
}
const TVector& tpetraOf(const NOX::Thyra::Vector& v) {
  using ThyraTpetraVector = Thyra::TpetraVector<double, LO, GO, NodeType>;
  return *solver_detail::castTo<const ThyraTpetraVector>(v.getThyraVector()).getConstTpetraVector();
}
OwnedValues ownedValues(const NOX::Abstract::Vector& v) {
  return valuesOf(tpetraOf(solver_detail::castTo<const NOX::Thyra::Vector>(v)));
}
double* ownedValues(NOX::Thyra::Vector& v) {
  using ThyraTpetraVector = Thyra::TpetraVector<double, LO, GO, NodeType>;
  auto& thyra = solver_detail::castTo<ThyraTpetraVector>(v.getThyraVector());
  return thyra.getTpetraVector()->getLocalViewHost(Tpetra::Access::ReadWrite).data();
}

// sum_i (sum_k c_k v_k[i])^2 over n values, k in index order. The term count is a template argument
// so that the inner loop unrolls (a runtime count cost ~30 instructions per value). Four partial
// sums, each over every fourth value (the remainder into the first), added at the end: one running
// sum waits for each addition before the next (four cycles a value, a norm of a 20-element model's
// 126 values 0.17 us, 1 % of a time step).
template <int Terms>
double squaredCombination(const double* const* v, const double* c, size_t n) {
  const auto square = [&](size_t i) {
    double value = c[0] * v[0][i];
    for (int k = 1; k < Terms; ++k) value += c[k] * v[k][i];
    return value * value;
  };
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += square(i);
    s1 += square(i + 1);
    s2 += square(i + 2);
    s3 += square(i + 3);
  }
  for (; i < n; ++i) s0 += square(i);
  return (s0 + s1) + (s2 + s3);
}

// |sum_k c_k v_k|_2 over all ranks for NOX vectors over Tpetra, in one pass over their owned values:
// the convergence measures need a few such norms per iteration, and NOX's vector updates and norms
// cost a Thyra round trip each (a tenth of a 20-element time step's instructions went there).
// Its bits may differ from Tpetra's own norm2 (one sum in index order) in the last place.
double combinationNorm(std::initializer_list<std::pair<double, OwnedValues>> terms) {
  constexpr size_t kMaxTerms = 3;
  const double* values[kMaxTerms] = {};
  double scale[kMaxTerms] = {};
  size_t count = 0, n = 0;
  for (const auto& [c, owned] : terms) {
    if (count == kMaxTerms) throw std::logic_error("pipelay::combinationNorm: at most 3 terms");
    values[count] = owned.data;
    n = owned.size;
    scale[count++] = c;
  }
  double sum = 0;
  switch (count) {
    case 1: sum = squaredCombination<1>(values, scale, n); break;
    case 2: sum = squaredCombination<2>(values, scale, n); break;
    case 3: sum = squaredCombination<3>(values, scale, n); break;
    default: throw std::logic_error("pipelay::combinationNorm: no terms");
  }
  return std::sqrt(globalSum(sum));
}

// The linear solves' tolerance (iterative solvers), relative to the right-hand side's norm: NOX's
// Newton steps and modified Newton's reused-tangent steps alike.
constexpr double kLinearTolerance = 1e-10;

// problem.evaluate returned false: unwinds NOX back to NewtonSolver::solve.
struct EvaluateFailed : std::runtime_error {
  EvaluateFailed() : std::runtime_error("problem.evaluate returned false") {}
};

// Largest point-column distance from the diagonal on one rank (for "default").
int pointBandwidth(const BlockGraph& g) {
  long long maxNodeDistance = 0;
  for (int r = 0; r < g.ownedCount(); ++r)
    for (int k = g.rowStart[r]; k < g.rowStart[r + 1]; ++k)
      maxNodeDistance =
          std::max(maxNodeDistance, std::llabs(g.overlapNodes[g.columns[k]] - g.ownedNodes[r]));
  return static_cast<int>(std::min<long long>(6 * maxNodeDistance + 5, 1 << 30));
}

// ---------------------------------------------------------------------------------------------
// The model evaluator: f(x) = residual, W = df/dx.
class ProblemModel : public Thyra::StateFuncModelEvaluatorBase<double> {
 public:
  ProblemModel(NonlinearProblem& problem, const solver_detail::JacobianStructure& s)
      : problem_(problem), structure_(s) {
    using MEB = Thyra::ModelEvaluatorBase;
    space_ = Thyra::createVectorSpace<double, LO, GO, NodeType>(s.rowMap);
    // On one rank the overlap is the owned rows: the iterate is read in place, with no import.
    if (!s.overlapMap->isSameAs(*s.rowMap)) {
      importer_ = rcp(new Tpetra::Import<LO, GO, NodeType>(s.rowMap, s.overlapMap));
      xOverlap_ = rcp(new TVector(s.overlapMap));
    }
    W_ = rcp(new Matrix(s.graph));
    W_->fillComplete();  // values zero; stays fill-complete (design notes)
    residualScratch_.resize(s.rowMap->getNodeNumElements());
    nValues_ = W_->getLocalMatrixHost().values.extent(0);

    MEB::InArgsSetup<double> in;
    in.setModelEvalDescription("pipelay::ProblemModel");
    in.setSupports(MEB::IN_ARG_x);
    inArgs_ = in;
    MEB::OutArgsSetup<double> out;
    out.setModelEvalDescription("pipelay::ProblemModel");
    out.setSupports(MEB::OUT_ARG_f);
    out.setSupports(MEB::OUT_ARG_W_op);
    outArgs_ = out;
    nominal_ = in;
    x0_ = Thyra::createMember(space_);
    Thyra::V_S(x0_.ptr(), 0.0);
    nominal_.set_x(x0_);
  }

  RCP<const Thyra::VectorSpaceBase<double>> get_x_space() const override { return space_; }
  RCP<const Thyra::VectorSpaceBase<double>> get_f_space() const override { return space_; }
  Thyra::ModelEvaluatorBase::InArgs<double> getNominalValues() const override { return nominal_; }
  Thyra::ModelEvaluatorBase::InArgs<double> createInArgs() const override { return inArgs_; }
  RCP<Thyra::LinearOpBase<double>> create_W_op() const override { return wOp(); }

  RCP<Thyra::LinearOpBase<double>> wOp() const {
    if (wOp_.is_null()) wOp_ = Thyra::tpetraLinearOp<double, LO, GO, NodeType>(space_, space_, W_);
    return wOp_;
  }
  RCP<const Thyra::VectorSpaceBase<double>> space() const { return space_; }

  void setFused(bool fused) {
    fused_ = fused;
    jacobianAtCachedX_ = false;
    residualOnlyNext_ = false;
  }
  // The next residual evaluation needs no Jacobian: it is probably the solve's last (the step about
  // to be taken already meets the update tolerance), or modified Newton reuses the factored one.
  // A fused evaluation then skips it; should NOX ask for it after all, it evaluates again.
  void residualOnlyNext() { residualOnlyNext_ = fused_; }
  void invalidateCache() { jacobianAtCachedX_ = false; }
  // How many times W's values were written: factors of W stay valid while this count stays.
  long jacobianWrites() const { return jacobianWrites_; }
  double evaluateSeconds() const { return evaluateSeconds_; }
  void resetTimers() { evaluateSeconds_ = 0; }

 protected:
  Thyra::ModelEvaluatorBase::OutArgs<double> createOutArgsImpl() const override { return outArgs_; }

  void evalModelImpl(const Thyra::ModelEvaluatorBase::InArgs<double>& inArgs,
                     const Thyra::ModelEvaluatorBase::OutArgs<double>& outArgs) const override {
    const RCP<Thyra::VectorBase<double>> fOut = outArgs.get_f();
    const RCP<Thyra::LinearOpBase<double>> wOut = outArgs.get_W_op();
    if (fOut.is_null() && wOut.is_null()) return;
    const TVector& x = *Converter::getConstTpetraVector(inArgs.get_x());

    Matrix* W = nullptr;
    if (!wOut.is_null()) {
      auto op = Converter::getTpetraOperator(wOut);
      W = dynamic_cast<Matrix*>(op.get());
      if (W == nullptr) throw std::logic_error("pipelay::ProblemModel: W is not a Tpetra::CrsMatrix");
    }
    if (fOut.is_null()) return evaluateJacobian(x, W);
    auto f = Converter::getTpetraVector(fOut);
    double* fValues = f->getLocalViewHost(Tpetra::Access::OverwriteAll).data();
    if (W != nullptr) {  // both
      ++jacobianWrites_;
      const bool ok = timedEvaluate(overlapIterate(x).data, fValues, localValues(*W));
      jacobianAtCachedX_ = false;
      if (!ok) throw EvaluateFailed();
      return;
    }
    evaluateResidual(x, fValues);
  }

 public:
  // The two evaluations NOX's group asks for, from the owned values of the iterate (TimedGroup
  // calls them directly, without a Thyra model evaluation's argument objects and casts).
  // f = residual; in fused mode also the Jacobian into W, for the request that follows.
  void evaluateResidual(const TVector& xOwned, double* f) const {
    const auto [x, nx] = overlapIterate(xOwned);
    if (fused_ && !residualOnlyNext_) {  // residual, and the Jacobian here for the coming request
      jacobianAtCachedX_ = false;
      ++jacobianWrites_;
      const bool ok = timedEvaluate(x, f, localValues(*W_));
      if (!ok) throw EvaluateFailed();
      cachedX_.assign(x, x + nx);
      jacobianAtCachedX_ = true;
      return;
    }
    jacobianAtCachedX_ = false;
    residualOnlyNext_ = false;
    if (!timedEvaluate(x, f, nullptr)) throw EvaluateFailed();
  }
  // The Jacobian into W (the model's own when null).
  void evaluateJacobian(const TVector& xOwned, Matrix* W = nullptr) const {
    if (W == nullptr) W = W_.get();
    const auto [x, nx] = overlapIterate(xOwned);
    if (fused_ && jacobianAtCachedX_ && W == W_.get() && cachedX_.size() == nx &&
        std::memcmp(cachedX_.data(), x, nx * sizeof(double)) == 0) {
      return;  // values were written by the residual evaluation at this very iterate
    }
    ++jacobianWrites_;
    const bool ok = timedEvaluate(x, residualScratch_.data(), localValues(*W));
    jacobianAtCachedX_ = false;
    if (!ok) throw EvaluateFailed();
  }

 private:
  // The iterate with this rank's overlap (its own values, in place, on one rank).
  OwnedValues overlapIterate(const TVector& xOwned) const {
    if (!importer_.is_null()) xOverlap_->doImport(xOwned, *importer_, Tpetra::INSERT);
    return valuesOf(importer_.is_null() ? xOwned : *xOverlap_);
  }
  double* localValues(const Matrix& W) const {
    auto values = W.getLocalMatrixHost().values;
    if (values.extent(0) != nValues_) throw std::logic_error("pipelay::ProblemModel: W changed");
    return values.data();
  }
  bool timedEvaluate(const double* x, double* r, double* J) const {
    const auto start = Clock::now();
    const bool ok = problem_.evaluate(x, r, J);
    evaluateSeconds_ += secondsSince(start);
    // Collective, like the evaluation itself: every rank evaluates at every iterate.
    const NonlinearProblem::ResidualScale local = problem_.residualScale();
    const double force = std::sqrt(globalSum(local.forceSquared));
    roundOff_ = std::sqrt(globalSum(local.roundOffSquared));
    forceScale_ = force > 0 || roundOff_ > 0 ? force : 1.0;
    return ok;
  }

 public:
  // The residual limit of the last evaluation: tolerance * force scale + round-off floor.
  double residualLimit(double tolerance) const { return tolerance * forceScale_ + roundOff_; }

 private:

  NonlinearProblem& problem_;
  solver_detail::JacobianStructure structure_;
  RCP<const Thyra::VectorSpaceBase<double>> space_;
  RCP<Tpetra::Import<LO, GO, NodeType>> importer_;
  RCP<TVector> xOverlap_;
  RCP<Matrix> W_;
  mutable RCP<Thyra::LinearOpBase<double>> wOp_;
  mutable std::vector<double> residualScratch_;
  mutable std::vector<double> cachedX_;
  mutable bool jacobianAtCachedX_ = false;
  bool fused_ = false;
  mutable bool residualOnlyNext_ = false;
  mutable long jacobianWrites_ = 0;
  size_t nValues_ = 0;
  mutable double evaluateSeconds_ = 0;
  mutable double forceScale_ = 1.0;
  mutable double roundOff_ = 0.0;
  Thyra::ModelEvaluatorBase::InArgs<double> inArgs_, nominal_;
  Thyra::ModelEvaluatorBase::OutArgs<double> outArgs_;
  RCP<Thyra::VectorBase<double>> x0_;
};

// ---------------------------------------------------------------------------------------------
// NOX group that times the linear solves (setup = numeric factorisation/preconditioner + solve),
// and tells the model when the Newton step it computed will meet the relative-update tolerance:
// the paper's epsilon of the coming iterate, |dx| / |d0 + x + dx|, is known before the step.
// In modified Newton (NewtonSettings::modifiedNewton) it also keeps track of the factored tangent:
// while nothing has written W since its factorisation, a residual is evaluated alone and the
// factors give the step from it (the reused tangent's step), which the next iteration takes when it
// contracts; otherwise NOX's Jacobian request evaluates a new tangent, which is factored as usual.
class TimedGroup : public NOX::Thyra::Group {
 public:
  // A reused tangent's step is taken when it is at most this share of the step before it: each
  // such step then gains a digit for the price of a residual, where a new tangent costs about three
  // residuals and its factorisation (and squares the error). (0.03 to 0.5 cost the dynamic J-lay
  // the same within 1 %; not taking them at all, 20 % more.)
  static constexpr double kMaxContraction = 0.1;

  TimedGroup(const NOX::Thyra::Vector& x0, const RCP<ProblemModel>& model,
             const RCP<const Thyra::LinearOpWithSolveFactoryBase<double>>& lowsFactory,
             double* seconds, double updateTolerance, RCP<const NOX::Abstract::Vector> start)
      : NOX::Thyra::Group(x0, model, model->wOp(), lowsFactory,
                          RCP<Thyra::PreconditionerBase<double>>(),
                          RCP<Thyra::PreconditionerFactoryBase<double>>(),
                          RCP<const Thyra::VectorBase<double>>(),
                          RCP<const Thyra::VectorBase<double>>(), RCP<Thyra::VectorBase<double>>(),
                          false, false, false),
        problemModel_(model), seconds_(seconds), updateTolerance_(updateTolerance),
        start_(std::move(start)),
        reusedStep_(Teuchos::rcp_dynamic_cast<NOX::Thyra::Vector>(x0.clone(NOX::ShapeCopy))) {}

  // The owned values of v: for this group's own vectors (x, F, the Newton step, the reused step,
  // the start displacement) looked up once and kept, with a reference that keeps the vector
  // alive (a host Tpetra vector keeps its storage for its lifetime); for any other vector, looked
  // up now. Each lookup goes through Thyra and makes a Kokkos view (reference counts, ~40 ns),
  // and a Newton iteration made some fifteen of them (kept: 1.5-2 % off a J-lay time step).
  OwnedValues values(const NOX::Abstract::Vector& v) const {
    for (int i = 0; i < cached_; ++i)
      if (cache_[i].vector.get() == &v) return cache_[i].values;
    const OwnedValues found = ownedValues(v);
    const auto keep = [&](const RCP<const NOX::Abstract::Vector>& vector) {
      cache_[cached_++] = {vector, found};
    };
    if (cached_ == kCached) return found;
    if (&v == x_vec_.get()) keep(x_vec_);
    else if (&v == f_vec_.get()) keep(f_vec_);
    else if (&v == newton_vec_.get()) keep(newton_vec_);
    else if (&v == reusedStep_.get()) keep(reusedStep_);
    else if (&v == start_.get()) keep(start_);
    return found;
  }
  double* data(NOX::Thyra::Vector& v) { return const_cast<double*>(values(v).data); }
  // values(v) through v's own group when that is a TimedGroup.
  static OwnedValues valuesIn(const NOX::Abstract::Group& group, const NOX::Abstract::Vector& v) {
    const auto* timed = solver_detail::castTo<const TimedGroup>(&group);
    return timed ? timed->values(v) : ownedValues(v);
  }

  // Modified Newton or not for the solve to come, which starts with a new tangent either way.
  void startSolve(bool modified) {
    modified_ = modified;
    factored_ = false;
    reusedStepHere_ = takeReusedStep_ = false;
    lastStepNewTangent_ = true;
  }
  // At the current iterate (after computeF): epsilon of the reused tangent's step from it, NaN
  // when there is none.
  double reusedTangentUpdate() const {
    return reusedStepHere_ ? reusedEpsilon_ : std::numeric_limits<double>::quiet_NaN();
  }
  // The iterate's error that step tells, as a relative update: its epsilon / (1 - theta), theta =
  // |step| / |step before|, the contraction of the reused tangent's iteration (the error of a
  // contraction is at most its next step over 1 - theta); infinite where it does not contract, NaN
  // when there is no such step.
  double reusedTangentError() const {
    if (!reusedStepHere_) return std::numeric_limits<double>::quiet_NaN();
    if (reusedNorm_ == 0) return 0.0;
    const double theta = reusedNorm_ / lastStepNorm_;
    return theta < 1 ? reusedEpsilon_ / (1 - theta) : std::numeric_limits<double>::infinity();
  }
  // Whatever moved x also makes the reused tangent's step at the old iterate stale. The copy in
  // place, as computeX and the assignment do (NOX's through Thyra cost ~1 us per solve's reset).
  void setX(const NOX::Abstract::Vector& y) override {
    reusedStepHere_ = takeReusedStep_ = false;
    const auto* v = solver_detail::castTo<const NOX::Thyra::Vector>(&y);
    if (v == nullptr || !right_weight_vec_.is_null()) return NOX::Thyra::Group::setX(y);
    resetIsValidFlags();
    normFKnown_ = false;
    copyValues(values(*v), *x_vec_);
  }
  using NOX::Thyra::Group::setX;
  // Whether the step into the current iterate solved with a tangent evaluated for it.
  bool lastStepNewTangent() const { return lastStepNewTangent_; }

  NOX::Abstract::Group::ReturnType computeNewton(Teuchos::ParameterList& p) override {
    if (takeReusedStep_) {  // the step computeF found, taken as the Newton direction
      copyValues(values(*reusedStep_), *newton_vec_);
      is_valid_newton_dir_ = true;
      lastStepNorm_ = reusedNorm_;
      lastStepNewTangent_ = false;
      return NOX::Abstract::Group::Ok;
    }
    const auto start = Clock::now();
    const auto status = weight_vec_.is_null() && right_weight_vec_.is_null()
                            ? newtonStep(p)
                            : NOX::Thyra::Group::computeNewton(p);
    *seconds_ += secondsSince(start);
    // Also when the linear solve fell short: NOX may take the step all the same (it rescues bad
    // Newton solves), only not reuse its factors.
    lastStepNewTangent_ = true;
    const NOX::Abstract::Vector& dx = getNewton();
    lastStepNorm_ = combinationNorm({{1.0, values(dx)}});
    if (status == NOX::Abstract::Group::Ok) {
      factored_ = true;
      factoredAt_ = problemModel_->jacobianWrites();
      if (relativeUpdate(lastStepNorm_, dx) <= updateTolerance_) problemModel_->residualOnlyNext();
    }
    return status;
  }

  // NOX's own vector operations go through Thyra and Kokkos: ~10k instructions for an update or a
  // norm of a few hundred values, where the arithmetic is a few hundred. These two, called several
  // times per Newton iteration, do the same arithmetic in place: the update in the same order (the
  // same bits but for fused multiply-adds, and exactly for full steps), the norm in four partial
  // sums (squaredCombination). A group with scaling vectors (none here) also updates its scaled
  // solution: NOX's own computeX then.
  void computeX(const NOX::Abstract::Group& grp, const NOX::Abstract::Vector& d,
                double step) override {
    reusedStepHere_ = takeReusedStep_ = false;
    if (!right_weight_vec_.is_null()) return NOX::Thyra::Group::computeX(grp, d, step);
    resetIsValidFlags();
    const OwnedValues base = valuesIn(grp, grp.getX());
    const double* direction = values(d).data;
    double* x = data(*x_vec_);
    for (size_t i = 0; i < base.size; ++i) x[i] = base.data[i] + step * direction[i];
  }
  // |F| is asked for some five times per evaluation (status tests, line search): computed once per
  // F. F changes only in computeF and in an assignment; everything else that moves x makes isF()
  // false, and computeF then starts afresh.
  double getNormF() const override {
    if (!isF()) return NOX::Thyra::Group::getNormF();  // NOX's error for a stale F
    if (!normFKnown_) {
      normF_ = combinationNorm({{1.0, values(*f_vec_)}});
      normFKnown_ = true;
    }
    return normF_;
  }
  // F and W straight from the model, as NOX::Thyra::Group::computeF/computeJacobian would have
  // them through a Thyra model evaluation: that one's argument objects, checks and casts cost as
  // much as 2 % of a J-lay time step.
  NOX::Abstract::Group::ReturnType computeF() override {
    if (isF()) return NOX::Abstract::Group::Ok;
    normFKnown_ = false;
    const bool reuse = modified_ && factored_ && problemModel_->jacobianWrites() == factoredAt_;
    if (reuse) problemModel_->residualOnlyNext();
    problemModel_->evaluateResidual(tpetraOf(*x_vec_), data(*f_vec_));
    is_valid_f_ = true;
    if (reuse) computeReusedStep();
    return NOX::Abstract::Group::Ok;
  }
  NOX::Abstract::Group::ReturnType computeJacobian() override {
    if (isJacobian()) return NOX::Abstract::Group::Ok;
    shared_jacobian_->getObject(this);  // this group's Jacobian from now on
    // Taking the reused tangent's step: W keeps its values, the factors theirs.
    if (!takeReusedStep_) problemModel_->evaluateJacobian(tpetraOf(*x_vec_));
    is_valid_jacobian_ = true;
    return NOX::Abstract::Group::Ok;
  }
  // NOX keeps the previous iterate's group (the relative-update test reads its x) as a clone,
  // assigned from the current one in every iteration. As a TimedGroup too, the assignment copies
  // x, F and the Newton direction in place, as computeX does (NOX's Thyra copies cost ~10k
  // instructions each, 5 % of a J-lay time step), with NOX::Thyra::Group::operator='s semantics
  // otherwise: flags, shared objects and the Jacobian's ownership. With scaling vectors (none
  // here): NOX's own assignment.
  TimedGroup(const TimedGroup& source, NOX::CopyType type)
      : NOX::Thyra::Group(source, type), problemModel_(source.problemModel_),
        seconds_(source.seconds_), updateTolerance_(source.updateTolerance_), start_(source.start_),
        reusedStep_(Teuchos::rcp_dynamic_cast<NOX::Thyra::Vector>(
            source.reusedStep_->clone(NOX::ShapeCopy))) {}
  RCP<NOX::Abstract::Group> clone(NOX::CopyType type) const override {
    return rcp(new TimedGroup(*this, type));
  }
  TimedGroup& operator=(const TimedGroup&) = delete;  // NOX assigns through the one below
  NOX::Abstract::Group& operator=(const NOX::Abstract::Group& source) override {
    normFKnown_ = false;
    const auto* timed = solver_detail::castTo<const TimedGroup>(&source);
    if (timed == nullptr || !right_weight_vec_.is_null() || !timed->right_weight_vec_.is_null())
      return NOX::Thyra::Group::operator=(source);
    const TimedGroup& g = *timed;
    copyValues(g.values(*g.x_vec_), *x_vec_);
    is_valid_f_ = g.is_valid_f_;
    is_valid_jacobian_ = g.is_valid_jacobian_;
    is_valid_newton_dir_ = g.is_valid_newton_dir_;
    is_valid_gradient_dir_ = g.is_valid_gradient_dir_;
    is_valid_lows_ = g.is_valid_lows_;
    if (isF()) {
      copyValues(g.values(*g.f_vec_), *f_vec_);
      normF_ = g.normF_;
      normFKnown_ = g.normFKnown_;
    }
    shared_jacobian_ = g.shared_jacobian_;
    lows_factory_ = g.lows_factory_;
    lop_ = g.lop_;
    losb_ = g.losb_;
    prec_factory_ = g.prec_factory_;
    prec_ = g.prec_;
    if (isNewton()) copyValues(g.values(*g.newton_vec_), *newton_vec_);
    if (isGradient()) *gradient_vec_ = *g.gradient_vec_;
    if (!g.weight_vec_.is_null()) weight_vec_ = g.weight_vec_;
    if (isJacobian()) shared_jacobian_->getObject(this);  // the ownership moves with a valid one
    rightScalingFirst_ = g.rightScalingFirst_;
    updatePreconditioner_ = g.updatePreconditioner_;
    last_linear_solve_status_ = g.last_linear_solve_status_;
    last_linear_solve_num_iters_ = g.last_linear_solve_num_iters_;
    last_linear_solve_achieved_tol_ = g.last_linear_solve_achieved_tol_;
    return *this;
  }

 private:
  void copyValues(const OwnedValues& from, NOX::Thyra::Vector& to) {
    std::copy(from.data, from.data + from.size, data(to));
  }
  // epsilon = |dx| / |d0 + x + dx| of a step dx from the current iterate (|dx| = dxNorm).
  double relativeUpdate(double dxNorm, const NOX::Abstract::Vector& dx) const {
    const double total =
        combinationNorm({{1.0, values(getX())}, {1.0, values(dx)}, {1.0, values(*start_)}});
    return total > 1e-30 ? dxNorm / total : dxNorm;
  }
  // NOX::Thyra::Group::computeNewton for a group without scaling vectors, without its layers (its
  // parameter look-ups and Thyra's assignment and scaling of the result cost ~1 us per step): the
  // factors of W (updateLOWS), J dx = F solved from zero, dx negated in place; the same solve
  // criteria and the same record of the linear solve.
  NOX::Abstract::Group::ReturnType newtonStep(Teuchos::ParameterList& p) {
    factorJacobian();
    const size_t n = values(*newton_vec_).size;
    double* dx = data(*newton_vec_);
    std::fill(dx, dx + n, 0.0);
    ::Thyra::SolveCriteria<double> criteria;
    criteria.requestedTol = p.get("Tolerance", 1.0e-6);
    criteria.solveMeasureType = ::Thyra::SolveMeasureType(::Thyra::SOLVE_MEASURE_NORM_RESIDUAL,
                                                          ::Thyra::SOLVE_MEASURE_NORM_INIT_RESIDUAL);
    const ::Thyra::SolveStatus<double> status = ::Thyra::solve<double>(
        *shared_jacobian_->getObject(), ::Thyra::NOTRANS, f_vec_->getThyraVector(),
        newton_vec_->getThyraRCPVector().ptr(), Teuchos::constPtr(criteria));
    if (!status.extraParameters.is_null()) {  // an iterative solver's count, as NOX keeps it
      const int iterations = status.extraParameters->get("Iteration Count", 0);
      Teuchos::ParameterList& output = p.sublist("Output");
      output.set("Last Iteration Count", iterations);
      output.set("Cumulative Iteration Count",
                 output.get("Cumulative Iteration Count", 0) + iterations);
      last_linear_solve_num_iters_ = iterations;
    }
    dx = data(*newton_vec_);
    for (size_t i = 0; i < n; ++i) dx[i] = -dx[i];
    last_linear_solve_achieved_tol_ = status.achievedTol;
    last_linear_solve_status_ = status.solveStatus == ::Thyra::SOLVE_STATUS_CONVERGED
                                    ? NOX::Abstract::Group::Ok
                                : status.solveStatus == ::Thyra::SOLVE_STATUS_UNCONVERGED
                                    ? NOX::Abstract::Group::NotConverged
                                    : NOX::Abstract::Group::Failed;
    return last_linear_solve_status_;
  }

  // NOX::Thyra::Group::updateLOWS for a group without scaling vectors or preconditioner (this
  // one's): the linear solver set up (factored) for W, from one linear-op source of W kept for
  // every factorisation where updateLOWS makes a new one each time (and runs a disabled Teuchos
  // timer): ~1 us per J-lay time step.
  void factorJacobian() {
    if (!prec_.is_null() || !prec_factory_.is_null()) return updateLOWS();
    if (is_valid_lows_) return;
    if (wSource_.is_null() || wSource_->getOp().get() != lop_.get())
      wSource_ = ::Thyra::defaultLinearOpSource<double>(lop_);
    lows_factory_->initializeOp(wSource_, shared_jacobian_->getObject(this).get(),
                                ::Thyra::SUPPORT_SOLVE_UNSPECIFIED);
    is_valid_lows_ = true;
  }

  // The reused tangent's step -J_f^{-1} F at the current iterate, its epsilon, and whether the
  // next iteration takes it. The factors are those of W's values (nothing wrote W since), so the
  // linear solver's own solve applies them.
  void computeReusedStep() {
    const size_t n = values(*reusedStep_).size;
    double* step = data(*reusedStep_);
    // An iterative solver starts from X: from zero, as NOX's own Newton solves do (from the last
    // step, a run would depend on its history, and a restart would not repeat it).
    std::fill(step, step + n, 0.0);
    ::Thyra::SolveCriteria<double> criteria;  // as NOX's own Newton solves ask
    criteria.requestedTol = kLinearTolerance;
    criteria.solveMeasureType = ::Thyra::SolveMeasureType(::Thyra::SOLVE_MEASURE_NORM_RESIDUAL,
                                                          ::Thyra::SOLVE_MEASURE_NORM_INIT_RESIDUAL);
    const auto start = Clock::now();
    const ::Thyra::SolveStatus<double> status = ::Thyra::solve<double>(
        *shared_jacobian_->getObject(), ::Thyra::NOTRANS, f_vec_->getThyraVector(),
        reusedStep_->getThyraRCPVector().ptr(), Teuchos::constPtr(criteria));
    *seconds_ += secondsSince(start);
    if (status.solveStatus != ::Thyra::SOLVE_STATUS_CONVERGED) {
      // An iterative solve that fell short gives a step too short to judge convergence by, or to
      // take: a new tangent, then.
      reusedStepHere_ = takeReusedStep_ = false;
      return;
    }
    for (size_t i = 0; i < n; ++i) step[i] = -step[i];
    reusedNorm_ = combinationNorm({{1.0, values(*reusedStep_)}});
    reusedEpsilon_ = relativeUpdate(reusedNorm_, *reusedStep_);
    reusedStepHere_ = true;
    takeReusedStep_ = std::isfinite(reusedNorm_) && reusedNorm_ <= kMaxContraction * lastStepNorm_;
  }

  RCP<ProblemModel> problemModel_;
  double* seconds_;
  double updateTolerance_;
  RCP<const NOX::Abstract::Vector> start_;
  mutable double normF_ = 0;
  mutable bool normFKnown_ = false;
  // Modified Newton's state: whether the linear solver holds factors of W's values (W written
  // factoredAt_ times then), the last step's norm and kind, and the reused tangent's step at the
  // current iterate.
  bool modified_ = false, factored_ = false;
  long factoredAt_ = 0;
  double lastStepNorm_ = 0;
  bool lastStepNewTangent_ = true;
  RCP<NOX::Thyra::Vector> reusedStep_;
  RCP<const ::Thyra::LinearOpSourceBase<double>> wSource_;  // factorJacobian's
  // values()' own vectors found so far (at most these five).
  struct Cached {
    RCP<const NOX::Abstract::Vector> vector;
    OwnedValues values;
  };
  static constexpr int kCached = 5;
  mutable Cached cache_[kCached];
  mutable int cached_ = 0;
  double reusedNorm_ = 0, reusedEpsilon_ = 0;
  bool reusedStepHere_ = false, takeReusedStep_ = false;
};

// ---------------------------------------------------------------------------------------------
// NOX's Newton direction with a constant forcing term and bad linear solves rescued (F, the
// Jacobian, the Newton step), the step copied into the direction in place: NOX's copy through
// Thyra cost ~1.4 us per J-lay time step.
class InPlaceNewtonDirection : public NOX::Direction::Generic {
 public:
  explicit InPlaceNewtonDirection(const Teuchos::ParameterList& linearSolver)
      : linearSolver_(linearSolver) {}
  bool reset(const RCP<NOX::GlobalData>&, Teuchos::ParameterList&) override { return true; }
  bool compute(NOX::Abstract::Vector& dir, NOX::Abstract::Group& soln,
               const NOX::Solver::Generic&) override {
    if (soln.computeF() != NOX::Abstract::Group::Ok)
      throw std::runtime_error("NOX::Direction::Newton::compute - Unable to compute F");
    if (soln.computeJacobian() != NOX::Abstract::Group::Ok)
      throw std::runtime_error("NOX::Direction::Newton::compute - Unable to compute Jacobian");
    soln.computeNewton(linearSolver_);  // a failed linear solve's step is taken all the same
    const OwnedValues step = TimedGroup::valuesIn(soln, soln.getNewton());
    std::copy(step.data, step.data + step.size,
              ownedValues(solver_detail::castTo<NOX::Thyra::Vector>(dir)));
    return true;
  }

 private:
  Teuchos::ParameterList linearSolver_;  // the "Newton" sublist's "Linear Solver"
};

class InPlaceNewtonFactory : public NOX::Direction::UserDefinedFactory {
 public:
  RCP<NOX::Direction::Generic> buildDirection(const RCP<NOX::GlobalData>&,
                                              Teuchos::ParameterList& direction) const override {
    return rcp(new InPlaceNewtonDirection(direction.sublist("Newton").sublist("Linear Solver")));
  }
};

// ---------------------------------------------------------------------------------------------
// Status tests.

// The paper's epsilon = |x_k - x_{k-1}| / |d0 + x_k| (2-norms), d0 the displacement at the start
// of the solve; |dx| itself when the denominator is ~0.
class RelativeUpdateTest : public NOX::StatusTest::Generic {
 public:
  RelativeUpdateTest(double tolerance, RCP<const NOX::Abstract::Vector> start)
      : tolerance_(tolerance), start_(std::move(start)) {}
  NOX::StatusTest::StatusType checkStatus(const NOX::Solver::Generic& solver,
                                          NOX::StatusTest::CheckType) override {
    // Evaluated whatever the check type: the iteration recorder reads epsilon() every iteration.
    if (solver.getNumIterations() == 0) {
      epsilon_ = std::numeric_limits<double>::quiet_NaN();
      return status_ = NOX::StatusTest::Unconverged;
    }
    const NOX::Abstract::Group& group = solver.getSolutionGroup();
    const OwnedValues x = TimedGroup::valuesIn(group, group.getX());
    const NOX::Abstract::Group& old = solver.getPreviousSolutionGroup();
    const OwnedValues xOld = TimedGroup::valuesIn(old, old.getX());
    const double dx = combinationNorm({{1.0, x}, {-1.0, xOld}});
    const double xn = combinationNorm({{1.0, x}, {1.0, TimedGroup::valuesIn(group, *start_)}});
    epsilon_ = xn > 1e-30 ? dx / xn : dx;
    status_ = (std::isfinite(epsilon_) && epsilon_ <= tolerance_) ? NOX::StatusTest::Converged
                                                                 : NOX::StatusTest::Unconverged;
    return status_;
  }
  NOX::StatusTest::StatusType getStatus() const override { return status_; }
  std::ostream& print(std::ostream& os, int indent) const override {
    for (int i = 0; i < indent; ++i) os << ' ';
    os << status_ << "Relative update |dx|/|x| = " << epsilon_ << " < " << tolerance_ << "\n";
    return os;
  }
  double epsilon() const { return epsilon_; }

 private:
  double tolerance_;
  double epsilon_ = std::numeric_limits<double>::quiet_NaN();
  NOX::StatusTest::StatusType status_ = NOX::StatusTest::Unevaluated;
  RCP<const NOX::Abstract::Vector> start_;
};

// Converged when |F| <= tolerance * force scale + round-off floor of the problem's last evaluation.
class ScaledResidualTest : public NOX::StatusTest::Generic {
 public:
  ScaledResidualTest(double tolerance, const ProblemModel& model)
      : tolerance_(tolerance), model_(model) {}
  NOX::StatusTest::StatusType checkStatus(const NOX::Solver::Generic& solver,
                                          NOX::StatusTest::CheckType) override {
    const double f = solver.getSolutionGroup().getNormF();
    limit_ = model_.residualLimit(tolerance_);
    status_ = f <= limit_ ? NOX::StatusTest::Converged : NOX::StatusTest::Unconverged;
    return status_;
  }
  NOX::StatusTest::StatusType getStatus() const override { return status_; }
  std::ostream& print(std::ostream& os, int indent) const override {
    for (int i = 0; i < indent; ++i) os << ' ';
    os << status_ << "|F| <= " << tolerance_ << " * force scale + round-off = " << limit_ << "\n";
    return os;
  }
  double limit() const { return limit_; }

 private:
  double tolerance_;
  const ProblemModel& model_;
  double limit_ = 0;
  NOX::StatusTest::StatusType status_ = NOX::StatusTest::Unevaluated;
};

// Modified Newton's alternative to RelativeUpdateTest (NewtonSettings::modifiedNewton): the
// iterate's error that the reused tangent's step from it tells (TimedGroup::reusedTangentError)
// meets the relative-update tolerance.
class ReusedTangentTest : public NOX::StatusTest::Generic {
 public:
  explicit ReusedTangentTest(double tolerance) : tolerance_(tolerance) {}
  NOX::StatusTest::StatusType checkStatus(const NOX::Solver::Generic& solver,
                                          NOX::StatusTest::CheckType) override {
    const auto& group = solver_detail::castTo<const TimedGroup>(solver.getSolutionGroup());
    const double error = group.reusedTangentError();  // NaN when there is no such step
    status_ = error <= tolerance_ ? NOX::StatusTest::Converged : NOX::StatusTest::Unconverged;
    return status_;
  }
  NOX::StatusTest::StatusType getStatus() const override { return status_; }
  std::ostream& print(std::ostream& os, int indent) const override {
    for (int i = 0; i < indent; ++i) os << ' ';
    os << status_ << "Reused tangent's relative update / (1 - contraction) < " << tolerance_ << "\n";
    return os;
  }

 private:
  double tolerance_;
  NOX::StatusTest::StatusType status_ = NOX::StatusTest::Unevaluated;
};

// Fails when |F| exceeds factor * |F_0| (|F_0| recorded at iteration 0 of each solve).
class RelativeDivergenceTest : public NOX::StatusTest::Generic {
 public:
  explicit RelativeDivergenceTest(double factor) : factor_(factor) {}
  NOX::StatusTest::StatusType checkStatus(const NOX::Solver::Generic& solver,
                                          NOX::StatusTest::CheckType) override {
    const double f = solver.getSolutionGroup().getNormF();
    if (solver.getNumIterations() == 0) initial_ = f;
    const double threshold = factor_ * std::max(initial_, std::numeric_limits<double>::min());
    status_ = f > threshold ? NOX::StatusTest::Failed : NOX::StatusTest::Unconverged;
    return status_;
  }
  NOX::StatusTest::StatusType getStatus() const override { return status_; }
  std::ostream& print(std::ostream& os, int indent) const override {
    for (int i = 0; i < indent; ++i) os << ' ';
    os << status_ << "Divergence: |F| > " << factor_ << " * |F_0| = " << factor_ * initial_ << "\n";
    return os;
  }
  double factor() const { return factor_; }

 private:
  double factor_;
  double initial_ = 0;
  NOX::StatusTest::StatusType status_ = NOX::StatusTest::Unevaluated;
};

// Last in the top-level combo: records |F| and epsilon of every iteration into the report.
class IterationRecorder : public NOX::StatusTest::Generic {
 public:
  explicit IterationRecorder(RCP<RelativeUpdateTest> update) : update_(std::move(update)) {}
  void attach(SolveReport* report) {
    report_ = report;
    sawInitial_ = false;
  }
  bool sawInitial() const { return sawInitial_; }
  NOX::StatusTest::StatusType checkStatus(const NOX::Solver::Generic& solver,
                                          NOX::StatusTest::CheckType) override {
    if (report_ != nullptr) {
      const double f = solver.getSolutionGroup().getNormF();
      const int k = solver.getNumIterations();
      if (k == 0) {
        sawInitial_ = true;
        report_->initialResidualNorm = f;
        report_->iterations.clear();
      } else if (static_cast<int>(report_->iterations.size()) < k) {
        NewtonIteration it;
        it.residualNorm = f;
        it.relativeUpdate = update_->epsilon();
        const auto& group = solver_detail::castTo<const TimedGroup>(solver.getSolutionGroup());
        it.newTangent = group.lastStepNewTangent();
        it.reusedTangentUpdate = group.reusedTangentUpdate();
        report_->iterations.push_back(it);
      }
    }
    return NOX::StatusTest::Unconverged;
  }
  NOX::StatusTest::StatusType getStatus() const override { return NOX::StatusTest::Unconverged; }
  std::ostream& print(std::ostream& os, int) const override { return os; }

 private:
  RCP<RelativeUpdateTest> update_;
  SolveReport* report_ = nullptr;
  bool sawInitial_ = false;
};

bool noxVerbose() { return std::getenv("PIPELAY_NOX_VERBOSE") != nullptr; }

RCP<Teuchos::ParameterList> noxParameters(bool backtrack) {
  auto p = rcp(new Teuchos::ParameterList("NOX"));
  p->set("Nonlinear Solver", "Line Search Based");
  auto& ls = p->sublist("Line Search");
  if (backtrack) {
    ls.set("Method", "Backtrack");
    auto& bt = ls.sublist("Backtrack");
    bt.set("Default Step", 1.0);
    bt.set("Minimum Step", 1e-10);
    bt.set("Recovery Step", 1e-3);
    bt.set("Max Iters", 40);
    bt.set("Reduction Factor", 0.5);
  } else {
    ls.set("Method", "Full Step");
    ls.sublist("Full Step").set("Full Step", 1.0);
  }
  auto& dir = p->sublist("Direction");
  dir.set("Method", "User Defined");
  dir.set("User Defined Direction Factory",
          RCP<NOX::Direction::UserDefinedFactory>(new InPlaceNewtonFactory));
  dir.sublist("Newton").sublist("Linear Solver").set("Tolerance", kLinearTolerance);
  p->sublist("Solver Options").set("Status Test Check Type", "Complete");
  auto& print = p->sublist("Printing");
  print.set("Output Information",
            noxVerbose() ? NOX::Utils::Error + NOX::Utils::Warning + NOX::Utils::OuterIteration +
                               NOX::Utils::OuterIterationStatusTest + NOX::Utils::LinearSolverDetails
                         : 0);
  return p;
}

std::string validNamesList() {
  std::string s;
  for (const auto& n : linearSolverNames()) s += (s.empty() ? "" : ", ") + ("\"" + n + "\"");
  return s;
}

// NOX times its linear solves with Teuchos timers, two per Newton iteration. Without MPI (a
// process not started by mpirun, see parallel.cpp) Teuchos::Time reads clock(), the process's CPU
// time: a system call that sums over all threads, 1.3 us on this VM, four per iteration (7 % of a
// J-lay time step). Each monitor also looks its name up in Teuchos' stacked timer. pipelay times
// the same work itself ("solver linear"), so the Teuchos timers are disabled: created here by
// name before NOX does (getNewCounter returns the existing one to NOX) and never started.
void disableNoxTimers() {
  Teuchos::TimeMonitor::setStackedTimer(Teuchos::null);
  for (const char* name : {"NOX Total Preconditioner Construction", "NOX Total Linear Solve"})
    Teuchos::TimeMonitor::getNewCounter(name)->disable();
}

bool allFinite(const std::vector<double>& v) {
  for (double d : v)
    if (!std::isfinite(d)) return false;
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
struct NewtonSolver::Impl {
  NonlinearProblem& problem;
  NewtonSettings settings;
  std::string solverName;
  solver_detail::JacobianStructure structure;
  RCP<ProblemModel> model;
  RCP<const Thyra::LinearOpWithSolveFactoryBase<double>> lowsFactory;
  double linearSeconds = 0;
  std::vector<double> start;  // solve()'s initial iterate, for the backtracking retry
  RCP<TimedGroup> group;
  RCP<Thyra::VectorBase<double>> xInit;
  RCP<Thyra::VectorBase<double>> startDisplacement;  // d0 of the relative-update test
  RCP<NOX::Thyra::Vector> xInitNox;
  RCP<RelativeUpdateTest> updateTest;
  RCP<ScaledResidualTest> normFTest;
  RCP<NOX::StatusTest::FiniteValue> finiteTest;
  RCP<NOX::StatusTest::MaxIters> maxItersTest;
  RCP<RelativeDivergenceTest> divergenceTest;
  RCP<IterationRecorder> recorder;
  RCP<NOX::StatusTest::Combo> tests;
  RCP<NOX::Solver::Generic> fullStep, backtrack;

  Impl(NonlinearProblem& p, const NewtonSettings& s) : problem(p), settings(s) {
    disableNoxTimers();
    const int ranks = Tpetra::getDefaultComm()->getSize();
    const std::string& name = settings.linearSolver;
    const auto& names = linearSolverNames();
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw std::invalid_argument("pipelay::NewtonSolver: unknown linear solver \"" + name +
                                  "\"; valid names: " + validNamesList());
    const BlockGraph& g = problem.graph();
    if (name == "default") {
      solverName = ranks > 1 ? "gmres" : (pointBandwidth(g) <= 60 ? "banded" : "klu2");
    } else {
      solverName = name;
    }
    if (ranks > 1 && solverName == "klu2")
      throw std::runtime_error(
          "pipelay::NewtonSolver: linear solver \"klu2\" (Amesos2 KLU2) gives wrong answers on "
          "more than one MPI rank in this Trilinos build; use \"gmres\" (or \"default\") with " +
          std::to_string(ranks) + " ranks");
    if (ranks > 1 && solverName == "banded")
      throw std::runtime_error(
          "pipelay::NewtonSolver: linear solver \"banded\" needs the whole matrix on one MPI "
          "rank; use \"gmres\" (or \"default\") with " + std::to_string(ranks) + " ranks");

    structure = solver_detail::buildJacobianStructure(g);
    model = rcp(new ProblemModel(problem, structure));
    lowsFactory = buildLinearSolver(ranks);

    xInit = Thyra::createMember(model->space());
    Thyra::V_S(xInit.ptr(), 0.0);
    xInitNox = rcp(new NOX::Thyra::Vector(xInit));
    startDisplacement = Thyra::createMember(model->space());
    Thyra::V_S(startDisplacement.ptr(), 0.0);
    const RCP<const NOX::Abstract::Vector> start = rcp(new NOX::Thyra::Vector(startDisplacement));
    group = rcp(new TimedGroup(*xInitNox, model, lowsFactory, &linearSeconds,
                               settings.relativeUpdateTolerance, start));
    updateTest = rcp(new RelativeUpdateTest(settings.relativeUpdateTolerance, start));
    normFTest = rcp(new ScaledResidualTest(settings.residualTolerance, *model));
    // |F| within its limit, and the relative update within its tolerance: the last step's or
    // (modified Newton) the reused tangent's next one's.
    auto update = rcp(new NOX::StatusTest::Combo(NOX::StatusTest::Combo::OR));
    update->addStatusTest(updateTest);
    update->addStatusTest(rcp(new ReusedTangentTest(settings.relativeUpdateTolerance)));
    auto converged = rcp(new NOX::StatusTest::Combo(NOX::StatusTest::Combo::AND));
    converged->addStatusTest(update);
    converged->addStatusTest(normFTest);
    finiteTest = rcp(new NOX::StatusTest::FiniteValue);
    maxItersTest = rcp(new NOX::StatusTest::MaxIters(settings.maxIterations));
    divergenceTest = rcp(new RelativeDivergenceTest(1e12));
    recorder = rcp(new IterationRecorder(updateTest));
    // First non-"unconverged" test wins: a non-finite residual before anything else, convergence
    // before the iteration limit; the recorder (last) sees every iteration.
    tests = rcp(new NOX::StatusTest::Combo(NOX::StatusTest::Combo::OR));
    tests->addStatusTest(finiteTest);
    tests->addStatusTest(converged);
    tests->addStatusTest(divergenceTest);
    tests->addStatusTest(maxItersTest);
    tests->addStatusTest(recorder);

    auto genericTests = Teuchos::rcp_implicit_cast<NOX::StatusTest::Generic>(tests);
    fullStep = NOX::Solver::buildSolver(group, genericTests, noxParameters(false));
    if (settings.lineSearchFallback)
      backtrack = NOX::Solver::buildSolver(group, genericTests, noxParameters(true));
  }

  // The linear solver's Thyra factory, built directly: Stratimikos' DefaultLinearSolverBuilder
  // would pick the same ones by name, but linking it loads ML, AztecOO, Amesos and Epetra's
  // adapters too (15 more Trilinos libraries, 39 instead of 24: 22 ms of every run's start-up,
  // 145 against 123 ms for `pipelay --help`) for solvers pipelay never uses. KLU2 and GMRES come
  // from a plugin, loaded only for them (plugins/plugin_library.h).
  RCP<const Thyra::LinearOpWithSolveFactoryBase<double>> buildLinearSolver(int ranks) {
    if (solverName == "banded") return solver_detail::makeBandedLowsFactory();
    const auto make = reinterpret_cast<decltype(&pipelay_make_optional_solver)>(
        pluginSymbol(solver_detail::kOptionalSolversPlugin, solver_detail::kMakeOptionalSolver));
    solver_detail::LowsFactory factory;
    make(solverName.c_str(), ranks, noxVerbose(), &factory);
    return factory;
  }

  void copyIn(const std::vector<double>& x) {
    auto t = Converter::getTpetraVector(xInit);
    auto v = t->getLocalViewHost(Tpetra::Access::OverwriteAll);
    std::memcpy(v.data(), x.data(), x.size() * sizeof(double));
  }
  // The solver's final iterate into x when every value is finite (x unchanged otherwise).
  static bool copyFiniteSolution(const NOX::Solver::Generic& solver, std::vector<double>& x) {
    const NOX::Abstract::Group& group = solver.getSolutionGroup();
    const OwnedValues v = TimedGroup::valuesIn(group, group.getX());
    for (size_t i = 0; i < v.size; ++i)
      if (!std::isfinite(v.data[i])) return false;
    x.assign(v.data, v.data + v.size);
    return true;
  }

  // One NOX run from x0; returns an empty string on convergence, else why it failed.
  std::string run(NOX::Solver::Generic& solver, std::vector<double>& x, SolveReport& report,
                  bool fused) {
    report.iterations.clear();
    model->setFused(fused);
    group->startSolve(fused && settings.modifiedNewton);
    copyIn(x);
    recorder->attach(&report);
    std::string failure;
    NOX::StatusTest::StatusType status = NOX::StatusTest::Unconverged;
    try {
      solver.reset(*xInitNox);
      status = solver.solve();
    } catch (const EvaluateFailed&) {
      std::ostringstream msg;
      msg << "problem.evaluate returned false (unusable iterate) "
          << (!recorder->sawInitial() ? std::string("at the initial iterate")
                  : "in Newton iteration " + std::to_string(report.iterations.size() + 1));
      failure = msg.str();
    } catch (const std::exception& e) {
      failure = "exception in Newton iteration " + std::to_string(report.iterations.size() + 1) +
                ": " + e.what();
    }
    const bool sawInitial = recorder->sawInitial();
    recorder->attach(nullptr);
    model->invalidateCache();

    const int k = static_cast<int>(report.iterations.size());
    // Formatted for a failure only (a stream costs 1 % of a J-lay time step).
    const auto norms = [&] {
      std::ostringstream text;
      text << std::setprecision(6) << "|F| = " << lastResidual(report)
           << ", relative update = " << (k > 0 ? report.iterations.back().relativeUpdate : NAN)
           << ", initial |F| = " << report.initialResidualNorm;
      return text.str();
    };
    if (failure.empty() && status != NOX::StatusTest::Converged) {
      std::ostringstream msg;
      if (finiteTest->getStatus() == NOX::StatusTest::Failed)
        msg << "non-finite residual (NOX FiniteValue test) at Newton iteration " << k;
      else if (divergenceTest->getStatus() == NOX::StatusTest::Failed)
        msg << "divergence at Newton iteration " << k << ": |F| grew beyond "
            << divergenceTest->factor() << " times the initial residual";
      else if (maxItersTest->getStatus() == NOX::StatusTest::Failed)
        msg << "no convergence within " << settings.maxIterations
            << " Newton iterations (need relative update <= " << settings.relativeUpdateTolerance
            << " and |F| <= " << normFTest->limit() << ")";
      else
        msg << "NOX stopped at Newton iteration " << k << " (line search or Newton step failed)";
      failure = msg.str();
    }
    // The final iterate replaces x when it is finite (also after a failure: it is what NOX ended
    // with); a non-finite one never leaves this function.
    const bool finite = sawInitial ? copyFiniteSolution(solver, x) : allFinite(x);
    if (!failure.empty()) return failure + "; " + norms();
    if (!finite) return "non-finite iterate after convergence; " + norms();
    return {};
  }
  static double lastResidual(const SolveReport& r) {
    return r.iterations.empty() ? r.initialResidualNorm : r.iterations.back().residualNorm;
  }
};

NewtonSolver::NewtonSolver(NonlinearProblem& problem, const NewtonSettings& settings)
    : impl_(std::make_unique<Impl>(problem, settings)) {}

NewtonSolver::~NewtonSolver() = default;

std::string NewtonSolver::linearSolverName() const { return impl_->solverName; }

SolveReport NewtonSolver::solve(std::vector<double>& x) {
  Impl& m = *impl_;
  SolveReport report;
  const size_t n = m.structure.rowMap->getNodeNumElements();
  if (x.size() != n) {
    report.failure = "initial iterate has " + std::to_string(x.size()) + " values, expected " +
                     std::to_string(n) + " (6 per owned node)";
    return report;
  }
  m.model->resetTimers();
  m.linearSeconds = 0;
  {
    auto t = Converter::getTpetraVector(m.startDisplacement);
    auto v = t->getLocalViewHost(Tpetra::Access::OverwriteAll);
    m.problem.startDisplacement(v.data());
  }
  report.initialResidualNorm = 0;

  std::vector<double>& x0 = m.start;  // kept from solve to solve: no allocation per time step
  x0 = x;
  std::string failure = m.run(*m.fullStep, x, report, /*fused=*/true);
  // Retry once from the initial iterate with a backtracking line search.
  if (!failure.empty() && !m.backtrack.is_null()) {
    std::vector<double> retry = x0;
    SolveReport second;
    const std::string failure2 = m.run(*m.backtrack, retry, second, /*fused=*/false);
    report.iterations = second.iterations;
    report.initialResidualNorm = second.initialResidualNorm;
    x.swap(retry);
    if (failure2.empty())
      failure.clear();
    else
      failure = "full Newton: " + failure + " | backtracking line search: " + failure2;
  }
  report.converged = failure.empty();
  report.failure = failure;
  report.evaluateSeconds = m.model->evaluateSeconds();
  report.linearSolveSeconds = m.linearSeconds;
  return report;
}

}  // namespace pipelay
