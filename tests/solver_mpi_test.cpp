// The solver layer on several ranks (ctest runs this under mpirun -np 2): the chain problem split
// over the ranks, solved with "gmres" and "default", must equal a serial dense Newton solution
// computed on every rank inside the test; "klu2" and "banded" must refuse to run.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/layout_check.h"
#include "solver/nox_solver.h"
#include "solver/parallel.h"
#include "solver/test_chain_problem.h"
#include "solver/test_dense_reference.h"

namespace pipelay {
namespace {

using testing::ChainProblem;

std::vector<double> serialReference(int nodes, double scale) {
  ChainProblem serial(nodes, 0, 1);
  serial.setLoadScale(scale);
  return testing::denseNewton(serial, std::vector<double>(6 * nodes, 0.0));
}

class Parallel : public ::testing::TestWithParam<std::string> {};

// Full and modified Newton (whose reused tangent's steps go through GMRES and its preconditioner
// without a new setup).
TEST_P(Parallel, MatchesSerialDenseNewton) {
  ASSERT_GE(mpiSize(), 2) << "run under mpirun -np 2";
  for (int nodes : {21, 60}) {
    for (double scale : {1.0, 10.0}) {
      for (bool modified : {false, true}) {
        ChainProblem problem(nodes, mpiRank(), mpiSize());
        problem.setLoadScale(scale);
        NewtonSettings s;
        s.linearSolver = GetParam();
        s.relativeUpdateTolerance = 1e-12;
        s.residualTolerance = 1e-9;
        s.modifiedNewton = modified;
        NewtonSolver solver(problem, s);
        EXPECT_EQ(solver.linearSolverName(), "gmres");
        std::vector<double> x(6 * problem.graph().ownedCount(), 0.0);
        const SolveReport report = solver.solve(x);
        ASSERT_TRUE(report.converged) << report.failure;
        const std::vector<double> all = allGather(x);
        const std::vector<double> expected = serialReference(nodes, scale);
        ASSERT_EQ(all.size(), expected.size());
        double d = 0, n = 0;
        for (size_t i = 0; i < all.size(); ++i) {
          d += (all[i] - expected[i]) * (all[i] - expected[i]);
          n += expected[i] * expected[i];
        }
        EXPECT_LT(std::sqrt(d / n), 1e-10) << nodes << " nodes, load " << scale
                                           << (modified ? ", modified Newton" : "");
        EXPECT_GE(report.iterations.size(), modified ? 1u : 2u);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(SolverLayer, Parallel, ::testing::Values("gmres", "default"));

TEST(SolverLayerParallel, DirectSolversRefuseSeveralRanks) {
  ASSERT_GE(mpiSize(), 2);
  ChainProblem problem(21, mpiRank(), mpiSize());
  for (const std::string name : {"klu2", "banded"}) {
    NewtonSettings s;
    s.linearSolver = name;
    EXPECT_THROW(NewtonSolver(problem, s), std::runtime_error) << name;
  }
}

TEST(SolverLayerParallel, HelpersAndLayout) {
  const int size = mpiSize(), rank = mpiRank();
  EXPECT_EQ(globalSum(1.0), static_cast<double>(size));
  EXPECT_EQ(globalMax(static_cast<double>(rank)), static_cast<double>(size - 1));
  std::vector<double> mine(rank + 1, static_cast<double>(rank));  // uneven chunks
  const std::vector<double> all = allGather(mine);
  ASSERT_EQ(all.size(), static_cast<size_t>(size * (size + 1) / 2));
  size_t i = 0;
  for (int r = 0; r < size; ++r)
    for (int k = 0; k <= r; ++k) EXPECT_EQ(all[i++], r);
  // The point-value layout on a distributed graph with ghost columns.
  ChainProblem problem(23, rank, size);
  std::vector<double> values(36 * problem.graph().blockCount());
  for (size_t v = 0; v < values.size(); ++v) values[v] = std::sin(1.0 + v + 1000.0 * rank);
  EXPECT_EQ(tpetraLayoutMismatch(problem.graph(), values), 0.0);
}

}  // namespace
}  // namespace pipelay
