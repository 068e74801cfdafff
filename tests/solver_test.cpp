// Tests of the Trilinos solver layer (src/solver): NewtonSolver with each linear solver on a chain
// of nonlinear springs, checked against an independent dense Newton (Eigen) and the residual itself;
// convergence rate, failure reporting, solver selection and the Tpetra value-layout assumption;
// the banded solver's solves with A and with A^T through its Thyra factory, against dense LUs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include <Teuchos_ParameterList.hpp>
#include <Thyra_DetachedMultiVectorView.hpp>
#include <Thyra_LinearOpWithSolveBase.hpp>
#include <Thyra_LinearOpWithSolveFactoryHelpers.hpp>
#include <Thyra_MultiVectorStdOps.hpp>
#include <Thyra_TpetraThyraWrappers.hpp>
#include <Tpetra_CrsMatrix.hpp>

#include "solver/banded_solver.h"
#include "solver/jacobian_structure.h"
#include "solver/layout_check.h"
#include "solver/nox_solver.h"
#include "solver/parallel.h"
#include "solver/test_chain_problem.h"
#include "solver/test_dense_reference.h"

namespace pipelay {
namespace {

using testing::ChainProblem;

double relativeDifference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0, n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    d += (a[i] - b[i]) * (a[i] - b[i]);
    n += b[i] * b[i];
  }
  return std::sqrt(d / n);
}

NewtonSettings tightSettings(const std::string& solver) {
  NewtonSettings s;
  s.linearSolver = solver;
  s.relativeUpdateTolerance = 1e-12;
  s.residualTolerance = 1e-9;
  return s;
}

// Every DOF independent: r = f(x), J = f'(x) (diagonal blocks only).
class DiagonalProblem : public NonlinearProblem {
 public:
  DiagonalProblem(int nodes, std::function<double(double)> f, std::function<double(double)> df)
      : f_(std::move(f)), df_(std::move(df)) {
    graph_.globalNodeCount = nodes;
    graph_.rowStart.push_back(0);
    for (int n = 0; n < nodes; ++n) {
      graph_.ownedNodes.push_back(n);
      graph_.overlapNodes.push_back(n);
      graph_.columns.push_back(n);
      graph_.rowStart.push_back(n + 1);
    }
  }
  const BlockGraph& graph() const override { return graph_; }
  bool evaluate(const double* x, double* r, double* J) override {
    for (int i = 0; i < 6 * graph_.ownedCount(); ++i) r[i] = f_(x[i]);
    if (J)
      for (int n = 0; n < graph_.ownedCount(); ++n)
        for (int a = 0; a < 6; ++a)
          for (int b = 0; b < 6; ++b) J[graph_.valueIndex(n, a, n, b)] = a == b ? df_(x[6 * n + a]) : 0;
    return true;
  }

 private:
  BlockGraph graph_;
  std::function<double(double)> f_, df_;
};

// The chain, sabotaged from the given evaluation on: evaluate returns false, or the residual is NaN.
class SabotagedChain : public ChainProblem {
 public:
  enum class Mode { ReturnFalse, NaN };
  SabotagedChain(int nodes, Mode mode, int fromEvaluation)
      : ChainProblem(nodes, 0, 1), mode_(mode), from_(fromEvaluation) {}
  bool evaluate(const double* x, double* r, double* J) override {
    ChainProblem::evaluate(x, r, J);
    if (evaluations() < from_) return true;
    if (mode_ == Mode::ReturnFalse) return false;
    r[0] = std::numeric_limits<double>::quiet_NaN();
    return true;
  }

 private:
  Mode mode_;
  int from_;
};

TEST(SolverLayer, LinearSolverNames) {
  EXPECT_EQ(linearSolverNames(), (std::vector<std::string>{"default", "banded", "klu2", "gmres"}));
}

TEST(SolverLayer, ParallelHelpersOnOneRank) {
  ASSERT_EQ(mpiSize(), 1);
  EXPECT_EQ(mpiRank(), 0);
  EXPECT_EQ(globalSum(2.5), 2.5);
  EXPECT_EQ(globalMax(-1.0), -1.0);
  EXPECT_EQ(allGather({1.0, 2.0}), (std::vector<double>{1.0, 2.0}));
}

// The BlockGraph value layout must be Tpetra's local CSR layout: a random sparsity with random
// values copied straight into the local values equals the matrix assembled by sumIntoGlobalValues.
TEST(SolverLayer, BlockLayoutIsTpetraLocalCsrLayout) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> value(-1, 1);
  BlockGraph g;
  const int nodes = 17;
  g.globalNodeCount = nodes;
  g.rowStart.push_back(0);
  for (int n = 0; n < nodes; ++n) {
    g.ownedNodes.push_back(n);
    g.overlapNodes.push_back(n);
    for (int m = 0; m < nodes; ++m)
      if (m == n || rng() % 4 == 0) g.columns.push_back(m);  // random, sorted, with the diagonal
    g.rowStart.push_back(static_cast<int>(g.columns.size()));
  }
  std::vector<double> values(36 * g.blockCount());
  for (double& v : values) v = value(rng);
  EXPECT_EQ(tpetraLayoutMismatch(g, values), 0.0);
}

class EachLinearSolver : public ::testing::TestWithParam<std::string> {};

TEST_P(EachLinearSolver, MatchesDenseNewtonReference) {
  for (int nodes : {21, 101}) {
    ChainProblem problem(nodes, 0, 1);
    problem.setLoadScale(3.0);
    NewtonSolver solver(problem, tightSettings(GetParam()));
    std::vector<double> x(6 * nodes, 0.0);
    const SolveReport report = solver.solve(x);
    ASSERT_TRUE(report.converged) << report.failure;
    EXPECT_TRUE(report.failure.empty());
    ChainProblem reference(nodes, 0, 1);
    reference.setLoadScale(3.0);
    const std::vector<double> expected = testing::denseNewton(reference, std::vector<double>(6 * nodes, 0.0));
    EXPECT_LT(relativeDifference(x, expected), 1e-10) << GetParam() << ", " << nodes << " nodes";
    EXPECT_LT(testing::residualNorm(reference, x), 1e-9);
    // The report: initial residual = |r(0)|, iterations recorded, the last one meets the tolerances.
    EXPECT_NEAR(report.initialResidualNorm,
                testing::residualNorm(reference, std::vector<double>(6 * nodes, 0.0)),
                1e-12 * report.initialResidualNorm);
    ASSERT_GE(report.iterations.size(), 2u);
    EXPECT_LE(report.iterations.back().residualNorm, 1e-9);
    EXPECT_LE(report.iterations.back().relativeUpdate, 1e-12);
    EXPECT_GT(report.evaluateSeconds, 0.0);
    EXPECT_GT(report.linearSolveSeconds, 0.0);
  }
}

// One solver object, several solves (the stage drivers' use): each matches its own reference.
TEST_P(EachLinearSolver, RepeatedSolvesReuseTheSolver) {
  const int nodes = 41;
  ChainProblem problem(nodes, 0, 1);
  NewtonSolver solver(problem, tightSettings(GetParam()));
  std::vector<double> x(6 * nodes, 0.0);
  for (double scale : {1.0, 4.0, -2.0}) {
    problem.setLoadScale(scale);
    const SolveReport report = solver.solve(x);  // starts from the previous solution
    ASSERT_TRUE(report.converged) << report.failure;
    ChainProblem reference(nodes, 0, 1);
    reference.setLoadScale(scale);
    EXPECT_LT(relativeDifference(x, testing::denseNewton(reference, std::vector<double>(6 * nodes, 0.0))),
              1e-10);
  }
}

// Newton's quadratic convergence: |F_{k+1}| <= C |F_k|^2 while |F_k| is above round-off.
TEST_P(EachLinearSolver, QuadraticConvergence) {
  const int nodes = 21;
  ChainProblem problem(nodes, 0, 1);
  problem.setLoadScale(30.0);  // strongly nonlinear: several iterations
  NewtonSolver solver(problem, tightSettings(GetParam()));
  std::vector<double> x(6 * nodes, 0.0);
  const SolveReport report = solver.solve(x);
  ASSERT_TRUE(report.converged) << report.failure;
  std::vector<double> norms{report.initialResidualNorm};
  for (const auto& it : report.iterations) norms.push_back(it.residualNorm);
  int checked = 0;
  bool quadraticPhase = false;
  for (size_t k = 0; k + 1 < norms.size(); ++k) {
    if (norms[k] < 1e-6) break;  // the next residual is at round-off
    const double ratio = norms[k + 1] / (norms[k] * norms[k]);
    if (norms[k] < 10.0) quadraticPhase = true;
    if (quadraticPhase) {
      EXPECT_LT(ratio, 0.1) << "iteration " << k << ": " << norms[k] << " -> " << norms[k + 1];
      ++checked;
    }
  }
  EXPECT_GE(checked, 2);
  EXPECT_GE(report.iterations.size(), 5u);
}

// Modified Newton (NewtonSettings::modifiedNewton) on a strongly nonlinear problem: new tangents
// while the reused one's steps do not contract (far from the solution), reused ones near it, and
// convergence, on the last step or on the reused tangent's next one, to the reference within the
// tolerance. That next step over 1 - theta, theta its contraction, bounds the iterate's error (as
// the convergence test takes it); 1.2 times the tolerance leaves room for the reference's own
// round-off and for |x|, against which the tolerance is relative, being ~1.
TEST_P(EachLinearSolver, ModifiedNewtonMeetsTheToleranceWithFewerTangents) {
  const int nodes = 21;
  const double tolerance = 1e-10;
  auto solve = [&](bool modified, SolveReport& report) {
    ChainProblem problem(nodes, 0, 1);
    problem.setLoadScale(30.0);
    NewtonSettings settings = tightSettings(GetParam());
    settings.relativeUpdateTolerance = tolerance;
    settings.modifiedNewton = modified;
    NewtonSolver solver(problem, settings);
    std::vector<double> x(6 * nodes, 0.0);
    report = solver.solve(x);
    return x;
  };
  SolveReport full, modified;
  solve(false, full);
  const std::vector<double> x = solve(true, modified);
  ASSERT_TRUE(full.converged) << full.failure;
  ASSERT_TRUE(modified.converged) << modified.failure;
  ChainProblem reference(nodes, 0, 1);
  reference.setLoadScale(30.0);
  const std::vector<double> expected = testing::denseNewton(reference, std::vector<double>(6 * nodes, 0.0));
  double norm = 0;
  for (double v : expected) norm += v * v;
  ASSERT_GT(norm, 1.0);  // |x| >= 1: the relative tolerance bounds the absolute error too
  EXPECT_LT(relativeDifference(x, expected), 1.2 * tolerance);

  int newTangents = 0, reused = 0;
  for (const NewtonIteration& it : full.iterations) EXPECT_TRUE(it.newTangent);
  for (const NewtonIteration& it : modified.iterations) (it.newTangent ? newTangents : reused) += 1;
  EXPECT_GE(newTangents, 2) << "far from the solution the reused tangent's steps do not contract";
  EXPECT_GE(reused, 1);
  EXPECT_LT(newTangents, static_cast<int>(full.iterations.size()));
  const NewtonIteration& last = modified.iterations.back();
  EXPECT_TRUE(last.relativeUpdate <= tolerance || last.reusedTangentUpdate <= tolerance)
      << last.relativeUpdate << ", " << last.reusedTangentUpdate;
  EXPECT_TRUE(std::isfinite(last.reusedTangentUpdate));  // checked where the factors fit
}

INSTANTIATE_TEST_SUITE_P(SolverLayer, EachLinearSolver,
                         ::testing::Values("banded", "klu2", "gmres", "default"));

TEST(SolverLayer, DefaultPicksBandedOnOneRank) {
  ChainProblem chain(21, 0, 1);
  EXPECT_EQ(NewtonSolver(chain, NewtonSettings{}).linearSolverName(), "banded");
  NewtonSettings s;
  s.linearSolver = "gmres";
  EXPECT_EQ(NewtonSolver(chain, s).linearSolverName(), "gmres");
  // A sparsity with a wide band (every node coupled to node 0): default falls back to KLU2.
  DiagonalProblem wide(21, [](double x) { return x; }, [](double) { return 1.0; });
  BlockGraph& g = const_cast<BlockGraph&>(wide.graph());
  g.columns.clear();
  g.rowStart = {0};
  for (int n = 0; n < 21; ++n) {
    if (n != 0) g.columns.push_back(0);
    g.columns.push_back(n);
    g.rowStart.push_back(static_cast<int>(g.columns.size()));
  }
  EXPECT_EQ(NewtonSolver(wide, NewtonSettings{}).linearSolverName(), "klu2");
}

TEST(SolverLayer, UnknownLinearSolverThrows) {
  ChainProblem chain(5, 0, 1);
  NewtonSettings s;
  s.linearSolver = "mumps";
  try {
    NewtonSolver solver(chain, s);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mumps"), std::string::npos) << what;
    for (const auto& name : linearSolverNames()) EXPECT_NE(what.find(name), std::string::npos) << what;
  }
}

// r = x^2 + 1 has no real root: a failure report, never an exception, never a non-finite x.
TEST(SolverLayer, NoSolutionIsReportedNotThrown) {
  for (const std::string name : {"banded", "klu2", "gmres"}) {
    DiagonalProblem problem(4, [](double x) { return x * x + 1; }, [](double x) { return 2 * x; });
    NewtonSettings s = tightSettings(name);
    s.maxIterations = 25;
    NewtonSolver solver(problem, s);
    std::vector<double> x(24, 0.7);
    SolveReport report;
    ASSERT_NO_THROW(report = solver.solve(x));
    EXPECT_FALSE(report.converged);
    EXPECT_FALSE(report.failure.empty());
    for (double v : x) EXPECT_TRUE(std::isfinite(v));
    // Without the fallback too.
    s.lineSearchFallback = false;
    NewtonSolver plain(problem, s);
    std::vector<double> y(24, 0.7);
    ASSERT_NO_THROW(report = plain.solve(y));
    EXPECT_FALSE(report.converged);
    EXPECT_NE(report.failure.find("25"), std::string::npos) << report.failure;  // the iteration limit
  }
}

TEST(SolverLayer, EvaluateReturningFalseIsReported) {
  SabotagedChain problem(21, SabotagedChain::Mode::ReturnFalse, 3);
  NewtonSettings s = tightSettings("banded");
  s.lineSearchFallback = false;
  NewtonSolver solver(problem, s);
  std::vector<double> x(126, 0.0);
  problem.setLoadScale(30.0);
  SolveReport report;
  ASSERT_NO_THROW(report = solver.solve(x));
  EXPECT_FALSE(report.converged);
  EXPECT_NE(report.failure.find("evaluate returned false"), std::string::npos) << report.failure;
  for (double v : x) EXPECT_TRUE(std::isfinite(v));
}

TEST(SolverLayer, EvaluateFailingAtTheStartIsReported) {
  SabotagedChain problem(21, SabotagedChain::Mode::ReturnFalse, 1);
  NewtonSolver solver(problem, tightSettings("klu2"));
  std::vector<double> x(126, 0.0);
  const SolveReport report = solver.solve(x);
  EXPECT_FALSE(report.converged);
  EXPECT_NE(report.failure.find("initial iterate"), std::string::npos) << report.failure;
}

TEST(SolverLayer, NonFiniteResidualIsReported) {
  for (const std::string name : {"banded", "gmres"}) {
    SabotagedChain problem(21, SabotagedChain::Mode::NaN, 3);
    problem.setLoadScale(30.0);
    NewtonSolver solver(problem, tightSettings(name));
    std::vector<double> x(126, 0.0);
    SolveReport report;
    ASSERT_NO_THROW(report = solver.solve(x));
    EXPECT_FALSE(report.converged);
    EXPECT_NE(report.failure.find("non-finite"), std::string::npos) << report.failure;
    for (double v : x) EXPECT_TRUE(std::isfinite(v));
  }
}

// r = atan(x) from x0 = 2: full Newton diverges (|x0| > 1.39), backtracking converges to x = 0,
// where epsilon falls back to |dx|.
TEST(SolverLayer, LineSearchFallbackRescuesFullNewton) {
  auto f = [](double x) { return std::atan(x); };
  auto df = [](double x) { return 1 / (1 + x * x); };
  DiagonalProblem problem(3, f, df);
  NewtonSettings s = tightSettings("banded");
  s.maxIterations = 40;
  {
    NewtonSolver solver(problem, s);
    std::vector<double> x(18, 2.0);
    const SolveReport report = solver.solve(x);
    ASSERT_TRUE(report.converged) << report.failure;
    for (double v : x) EXPECT_LT(std::abs(v), 1e-9);
  }
  s.lineSearchFallback = false;
  NewtonSolver solver(problem, s);
  std::vector<double> x(18, 2.0);
  const SolveReport report = solver.solve(x);
  EXPECT_FALSE(report.converged);
  EXPECT_FALSE(report.failure.empty());
  for (double v : x) EXPECT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace pipelay

namespace pipelay {
namespace {

// A linear chain A x = b of n nodes whose first diagonal block is singular (all zero): block LU
// without pivoting across blocks cannot factor it, yet the system is regular through the coupling.
// The banded solver must notice and fall back to its band LU (row pivoting), not return garbage.
class SingularFirstBlockChain : public NonlinearProblem {
 public:
  explicit SingularFirstBlockChain(int n) : A_(Eigen::MatrixXd::Zero(6 * n, 6 * n)), b_(6 * n) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-1, 1);
    graph_.globalNodeCount = n;
    graph_.rowStart.push_back(0);
    for (int r = 0; r < n; ++r) {
      graph_.ownedNodes.push_back(r);
      graph_.overlapNodes.push_back(r);
      for (int c = std::max(0, r - 1); c <= std::min(n - 1, r + 1); ++c) {
        graph_.columns.push_back(c);
        for (int a = 0; a < 6; ++a)
          for (int k = 0; k < 6; ++k)
            A_(6 * r + a, 6 * c + k) = r == c ? (r == 0 ? 0.0 : 8.0 * (a == k) + u(rng)) : u(rng);
      }
      graph_.rowStart.push_back(static_cast<int>(graph_.columns.size()));
    }
    for (int i = 0; i < 6 * n; ++i) b_[i] = u(rng);
  }
  const BlockGraph& graph() const override { return graph_; }
  bool evaluate(const double* x, double* r, double* J) override {
    const Eigen::Map<const Eigen::VectorXd> xv(x, A_.cols());
    Eigen::Map<Eigen::VectorXd>(r, A_.rows()) = A_ * xv - b_;
    if (J)
      for (int row = 0; row < graph_.ownedCount(); ++row)
        for (int k = graph_.rowStart[row]; k < graph_.rowStart[row + 1]; ++k)
          for (int a = 0; a < 6; ++a)
            for (int c = 0; c < 6; ++c)
              J[graph_.valueIndex(row, a, k, c)] = A_(6 * row + a, 6 * graph_.columns[k] + c);
    return true;
  }
  Eigen::VectorXd exact() const { return A_.fullPivLu().solve(b_); }

 private:
  BlockGraph graph_;
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
};

TEST(SolverLayer, BandedSolverFallsBackWhenABlockPivotVanishes) {
  SingularFirstBlockChain problem(8);
  NewtonSettings s;
  s.linearSolver = "banded";
  s.residualTolerance = 1e-10;
  NewtonSolver solver(problem, s);
  std::vector<double> x(6 * 8, 0.0);
  const SolveReport report = solver.solve(x);
  ASSERT_TRUE(report.converged) << report.failure;
  const Eigen::VectorXd exact = problem.exact();
  EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(x.data(), x.size()) - exact).norm(), 1e-9 * exact.norm());
}

}  // namespace
}  // namespace pipelay

namespace pipelay {
namespace {

// The banded solver's solves with A^T (Thyra::TRANS), which nothing above reaches (NOX solves with
// the Jacobian only), called directly through its Thyra factory on a Tpetra matrix in the
// BlockGraph layout and checked, with the solves with A, against dense LUs (Eigen, full pivoting)
// of A and A^T.

using solver_detail::CrsMatrix;
using Lo = CrsMatrix::local_ordinal_type;
using Go = CrsMatrix::global_ordinal_type;
using Node = CrsMatrix::node_type;

// `nodes` nodes on one rank, node i coupled to i-1, i, i+1: the layout the block LU recognises.
BlockGraph chainGraph(int nodes) {
  BlockGraph g;
  g.globalNodeCount = nodes;
  g.rowStart.push_back(0);
  for (int r = 0; r < nodes; ++r) {
    g.ownedNodes.push_back(r);
    g.overlapNodes.push_back(r);
    for (int c = std::max(0, r - 1); c <= std::min(nodes - 1, r + 1); ++c) g.columns.push_back(c);
    g.rowStart.push_back(static_cast<int>(g.columns.size()));
  }
  return g;
}

// A dense matrix with the sparsity of chainGraph, as a Thyra operator around a Tpetra::CrsMatrix
// whose local CSR values are written in the BlockGraph layout (what NewtonSolver hands the solver).
Teuchos::RCP<const Thyra::LinearOpBase<double>> crsOperator(const BlockGraph& g,
                                                             const Eigen::MatrixXd& A) {
  const solver_detail::JacobianStructure s = solver_detail::buildJacobianStructure(g);
  auto matrix = Teuchos::rcp(new CrsMatrix(s.graph));
  matrix->resumeFill();
  {
    auto values = matrix->getLocalMatrixHost().values;
    for (int r = 0; r < g.ownedCount(); ++r)
      for (int k = g.rowStart[r]; k < g.rowStart[r + 1]; ++k)
        for (int a = 0; a < 6; ++a)
          for (int b = 0; b < 6; ++b)
            values(g.valueIndex(r, a, k, b)) = A(6 * r + a, 6 * g.columns[k] + b);
  }
  matrix->fillComplete();
  const auto space = Thyra::createVectorSpace<double, Lo, Go, Node>(s.rowMap);
  return Thyra::tpetraLinearOp<double, Lo, Go, Node>(space, space, matrix);
}

// Random, non-symmetric, on the chain sparsity with all 36 entries of every block non-zero:
// diagonal blocks 20 I + U(-1, 1), off-diagonal blocks U(-1, 1). A point row (and a point column)
// then holds at most 17 off-diagonal entries below 1 in magnitude against a diagonal above 19: A
// and A^T are strictly diagonally dominant by more than 2, for any seed. So block LU without
// pivoting across blocks is stable (the Schur complements stay dominant), and |A^-1|_inf < 1/2
// (Varah), |A|_inf < 38: cond_inf(A) < 19, likewise for A^T.
Eigen::MatrixXd randomChainMatrix(int nodes, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6 * nodes, 6 * nodes);
  for (int r = 0; r < nodes; ++r)
    for (int c = std::max(0, r - 1); c <= std::min(nodes - 1, r + 1); ++c)
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b)
          A(6 * r + a, 6 * c + b) = (r == c && a == b ? 20.0 : 0.0) + u(rng);
  return A;
}

// op(A) X = B by the LOWS. One column goes in a Thyra::TpetraVector (the solver's in-place path,
// the one NOX takes), several in a multivector (its detached-view path). X starts as NaN: a direct
// solve must overwrite it, not start from it.
Eigen::MatrixXd thyraSolve(const Thyra::LinearOpWithSolveBase<double>& lows, Thyra::EOpTransp t,
                           const Eigen::MatrixXd& B) {
  const auto space = lows.domain();  // square: the range too
  const int m = static_cast<int>(B.cols());
  Teuchos::RCP<Thyra::MultiVectorBase<double>> b, x;
  if (m == 1) {
    b = Thyra::createMember(space);
    x = Thyra::createMember(space);
  } else {
    b = Thyra::createMembers(space, m);
    x = Thyra::createMembers(space, m);
  }
  {
    Thyra::DetachedMultiVectorView<double> v(*b);
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < B.rows(); ++i) v(i, j) = B(i, j);
  }
  Thyra::assign(x.ptr(), std::numeric_limits<double>::quiet_NaN());
  const Thyra::SolveStatus<double> status = Thyra::solve<double>(lows, t, *b, x.ptr());
  EXPECT_EQ(status.solveStatus, Thyra::SOLVE_STATUS_CONVERGED);
  Eigen::MatrixXd X(B.rows(), m);
  const Thyra::ConstDetachedMultiVectorView<double> v(*x);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < B.rows(); ++i) X(i, j) = v(i, j);
  return X;
}

// max over the columns of |X_j - R_j| / |R_j|.
double columnRelativeError(const Eigen::MatrixXd& X, const Eigen::MatrixXd& R) {
  return ((X - R).colwise().norm().array() / R.colwise().norm().array()).maxCoeff();
}

// Solves (S A) x = b and (S A)^T y = b by the banded solver ("Method" = method) for random b (one
// column and two), S = diag(rowScale) exact (powers of two), and compares with the dense LUs of A
// and A^T:  (S A) x = b  <=>  x = A^-1 S^-1 b,   (S A)^T y = b  <=>  y = S^-1 A^-T b.
// The errors are measured as those of the unscaled problems, |x - x_ref| and |S (y - y_ref)|
// relative to |x_ref| and |S y_ref|: that is what a componentwise backward-stable solve of the
// scaled system bounds (a componentwise perturbation of S A is one of A, of the same relative
// size), and it weighs y's components of the scaled-up rows, 2^33 smaller than the others, by
// their row scale instead of letting them vanish in the norm.
//
// Tolerance 1e-12: a backward-stable solve errs by about cond(A) n eps, below 19 * 54 * 1.1e-16
// = 1.1e-13 here (cond_inf < 19, randomChainMatrix), and the dense reference by as much. Measured:
// 1e-16 to 2e-15 (cond_2(A) = 1.1 to 1.4; the band LU, pivoting on unscaled rows, is the 2e-15 on
// the scaled matrix). A wrong solve (sign, transpose, pivot order, a missing block) errs by O(1).
//
// With "auto" the block LU must have answered, both times: a checked block-LU solution whose
// backward error stays above 1e-12 after refinement is silently replaced by the band LU's, so
// without this check a broken block LU could pass on the fallback's answer.
void checkSolvesWithTranspose(const std::string& method, const Eigen::MatrixXd& A,
                              const Eigen::VectorXd& rowScale, std::mt19937& rng) {
  const int n = static_cast<int>(A.rows());
  const auto factory = solver_detail::makeBandedLowsFactory();
  auto parameters = Teuchos::rcp(new Teuchos::ParameterList);
  parameters->set("Method", method);
  factory->setParameterList(parameters);
  const auto lows =
      Thyra::linearOpWithSolve(*factory, crsOperator(chainGraph(n / 6), rowScale.asDiagonal() * A));
  ASSERT_TRUE(Thyra::solveSupports(*lows, Thyra::NOTRANS));
  ASSERT_TRUE(Thyra::solveSupports(*lows, Thyra::TRANS));
  const std::string factorisation = method == "auto" ? "block-tridiagonal LU" : "LAPACK band LU";

  const Eigen::FullPivLU<Eigen::MatrixXd> lu(A), luTransposed(A.transpose());
  const auto S = rowScale.asDiagonal();
  const auto inverseS = rowScale.cwiseInverse().asDiagonal();
  std::uniform_real_distribution<double> u(-1, 1);
  for (int columns : {1, 2}) {
    SCOPED_TRACE(std::to_string(columns) + " right-hand side(s)");
    Eigen::MatrixXd B(n, columns);
    for (int j = 0; j < columns; ++j)
      for (int i = 0; i < n; ++i) B(i, j) = u(rng);

    const Eigen::MatrixXd x = thyraSolve(*lows, Thyra::NOTRANS, B);
    const Eigen::MatrixXd xReference = lu.solve(inverseS * B);
    EXPECT_LT(columnRelativeError(x, xReference), 1e-12);
    EXPECT_NE(lows->description().find(factorisation), std::string::npos)
        << "after A x = b: " << lows->description();

    const Eigen::MatrixXd y = thyraSolve(*lows, Thyra::TRANS, B);
    const Eigen::MatrixXd yReference = inverseS * luTransposed.solve(B);
    EXPECT_LT(columnRelativeError(S * y, S * yReference), 1e-12);
    EXPECT_NE(lows->description().find(factorisation), std::string::npos)
        << "after A^T y = b: " << lows->description();
  }
}

TEST(SolverLayer, BandedSolverSolvesWithTheTranspose) {
  std::mt19937 rng(31);
  for (const std::string method : {"auto", "band"})
    for (int nodes : {1, 2, 9}) {  // one diagonal block alone; the ends only; an interior
      SCOPED_TRACE(method + ", " + std::to_string(nodes) + " nodes");
      const Eigen::MatrixXd A = randomChainMatrix(nodes, rng);
      checkSolvesWithTranspose(method, A, Eigen::VectorXd::Ones(6 * nodes), rng);
    }
}

// The same with rows 10 orders of magnitude apart, as in Jacobians with prescribed DOF (identity
// rows) next to stiffness rows of 1e10: rows 0 and 3 of the first block row scaled by 2^33
// (8.6e9), the other rows of that block row and of the rest as they were. The block LU scales the
// rows of each diagonal block before pivoting (the pivot choice and the tiny-pivot test would
// otherwise follow units), and its backward-error check is componentwise for this spread; both
// act on the transposed solve too, where the scaling turns into a column scaling of A^T.
TEST(SolverLayer, BandedSolverSolvesWithTheTransposeOfARowScaledMatrix) {
  std::mt19937 rng(37);
  for (const std::string method : {"auto", "band"})
    for (int nodes : {1, 2, 9}) {
      SCOPED_TRACE(method + ", " + std::to_string(nodes) + " nodes");
      const Eigen::MatrixXd A = randomChainMatrix(nodes, rng);
      Eigen::VectorXd rowScale = Eigen::VectorXd::Ones(6 * nodes);
      rowScale[0] = rowScale[3] = std::ldexp(1.0, 33);
      checkSolvesWithTranspose(method, A, rowScale, rng);
    }
}

// The same with the point rows of every node reversed (row 6r + a of A to 6r + 5 - a): the
// diagonal blocks keep their dominant 20s, now on the anti-diagonal, and a diagonal of U(-1, 1)
// entries, so eliminating in order meets multipliers of about 20 / U(-1, 1), past the block LU's
// threshold, and each block must be factored with its row exchanges (the block LU's own, not the
// band LU's: the permutation stays inside the blocks, so pivoting across them is still not needed).
TEST(SolverLayer, BandedSolverExchangesRowsInsideBlocksWhoseDiagonalIsSmall) {
  std::mt19937 rng(41);
  for (int nodes : {1, 2, 9}) {
    SCOPED_TRACE(std::to_string(nodes) + " nodes");
    const Eigen::MatrixXd A = randomChainMatrix(nodes, rng);
    Eigen::MatrixXd reversed = A;
    for (int r = 0; r < nodes; ++r)
      for (int a = 0; a < 6; ++a) reversed.row(6 * r + a) = A.row(6 * r + 5 - a);
    checkSolvesWithTranspose("auto", reversed, Eigen::VectorXd::Ones(6 * nodes), rng);
  }
}

// Only the first solve after a factorisation has its backward error checked (banded_solver.cpp,
// kMaxBackwardError): a new factorisation must be checked again. The same solver first factors a
// well-conditioned chain (its second solve goes unchecked), then [[e I, I], [I, I]] with e = 1e-13:
// cond_2 = 2.6, but without pivoting across blocks S_1 = I - I / e grows to 1e13, and the block
// LU's solution x_0 = b_0 / e - x_1 / e errs by ~1e-3 (1e13 times round-off). Checked, its
// backward error (~1e-3 in the second block row) sends it to refinement, whose correction comes
// out accurate (its right-hand side is small where the growth is), and the solution errs by ~1e-16
// as the dense reference (full pivoting) does: tolerance 1e-12, as above. Unchecked, it would be
// off by the 1e-3. (Measured: the test fails when initialize keeps the previous factors' flag, and
// when a refined solution lets the next solve go unchecked.)
TEST(SolverLayer, BandedSolverChecksTheFirstSolveOfEveryFactorisation) {
  std::mt19937 rng(43);
  const auto factory = solver_detail::makeBandedLowsFactory();
  const BlockGraph graph = chainGraph(2);
  const Eigen::MatrixXd stable = randomChainMatrix(2, rng);
  const auto lows = Thyra::linearOpWithSolve(*factory, crsOperator(graph, stable));
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd B(12, 1);
  for (int i = 0; i < 12; ++i) B(i, 0) = u(rng);
  for (int solve = 0; solve < 2; ++solve)
    EXPECT_LT(columnRelativeError(thyraSolve(*lows, Thyra::NOTRANS, B), stable.fullPivLu().solve(B)),
              1e-12);
  ASSERT_NE(lows->description().find("block-tridiagonal LU"), std::string::npos);

  Eigen::MatrixXd growing = Eigen::MatrixXd::Identity(12, 12);
  growing.topLeftCorner(6, 6) *= 1e-13;
  growing.topRightCorner(6, 6).setIdentity();
  growing.bottomLeftCorner(6, 6).setIdentity();
  Thyra::initializeOp(*factory, crsOperator(graph, growing), lows.ptr());
  // Factors that needed refinement need it at every solve: the second is checked too.
  for (int solve = 0; solve < 2; ++solve, B = -2 * B.reverse().eval())
    EXPECT_LT(columnRelativeError(thyraSolve(*lows, Thyra::NOTRANS, B), growing.fullPivLu().solve(B)),
              1e-12) << "solve " << solve;
}

}  // namespace
}  // namespace pipelay
