// The solver layer's view of a problem, free of Trilinos types: a residual and a block-sparse
// Jacobian over 6 DOF per node. The Trilinos glue (nox_solver.h) maps this onto Tpetra/Thyra/NOX;
// the stage drivers implement it. Keeping Trilinos out of this header keeps it out of physics.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace pipelay {

constexpr int kDofPerNode = 6;

// Sparsity of the Jacobian in 6x6 node blocks, for the rows this rank owns.
//  - ownedNodes: global node ids owned here, one contiguous ascending chunk.
//  - overlapNodes: the owned nodes (in order) followed by the ghost nodes the owned rows couple to
//    (ascending); a vector "on the overlap" holds 6 values per overlap node in this order. Owned
//    first is Tpetra's column-map convention, which Ifpack2 relies on (local row i = local column
//    i); with ghosts in between, its incomplete factorisations pick the wrong diagonal.
//  - rowStart/columns: CSR over blocks; row r (owned node r) couples to overlap nodes
//    columns[rowStart[r] .. rowStart[r+1]), in ascending overlap index.
// Point values are stored as a CSR matrix with point rows (node r, dof a) and sorted point columns:
//   value(r, a, k, b) at  36*rowStart[r] + a*6*n_r + 6*(k - rowStart[r]) + b,  n_r = blocks in row r,
// which is exactly Tpetra's local CSR layout when the column map is the overlap map.
struct BlockGraph {
  std::vector<long long> ownedNodes;
  std::vector<long long> overlapNodes;
  std::vector<int> rowStart;
  std::vector<int> columns;
  long long globalNodeCount = 0;

  int ownedCount() const { return static_cast<int>(ownedNodes.size()); }
  int overlapCount() const { return static_cast<int>(overlapNodes.size()); }
  int blockCount() const { return static_cast<int>(columns.size()); }
  // Index into the value array of point (row node r, dof a) x (block k, dof b).
  int valueIndex(int r, int a, int k, int b) const {
    const int n = rowStart[r + 1] - rowStart[r];
    return 36 * rowStart[r] + a * 6 * n + 6 * (k - rowStart[r]) + b;
  }
};

class NonlinearProblem {
 public:
  virtual ~NonlinearProblem() = default;
  virtual const BlockGraph& graph() const = 0;
  // Evaluates at the iterate x, given on the overlap (6 per overlap node). Writes the residual of
  // the owned rows (6 per owned node) and, when jacobianValues is not null, the Jacobian values in
  // the layout above (36 * blockCount values, all of them overwritten).
  // Returns false when the iterate is unusable (non-finite values); the solver then fails the step.
  virtual bool evaluate(const double* x, double* residual, double* jacobianValues) = 0;
  // What the residual is judged against, for the rows owned here at the last evaluate():
  //  - forceSquared: the sum of squared norms of every contribution before they cancel (internal
  //    forces, loads, ...): the forces in play;
  //  - roundOffSquared: the same for the smallest force each contribution can resolve (a stiff
  //    element's force carries round-off of its stiffness times 1e-16 of its coordinates).
  // The solver sums both over the ranks and converges when
  //   |R| <= residualTolerance * sqrt(forceSquared) + sqrt(roundOffSquared).
  // All zero (the default) makes the tolerance absolute.
  struct ResidualScale {
    double forceSquared = 0, roundOffSquared = 0;
  };
  virtual ResidualScale residualScale() const { return {}; }
  // The displacement the structure already has when the solve starts (owned rows, 6 per node),
  // so that the paper's epsilon = |delta d| / |d| measures d as the total displacement, start plus
  // iterate: with the iterate alone, a tiny step would have a tiny |d| and a meaningless epsilon.
  // Zero by default.
  virtual void startDisplacement(double* owned) const {
    for (int i = 0; i < kDofPerNode * graph().ownedCount(); ++i) owned[i] = 0.0;
  }
};

// What a nonlinear solve reports back.
struct NewtonIteration {
  double residualNorm = 0;      // |R| (2-norm) after the iteration
  double relativeUpdate = 0;    // the paper's epsilon = |delta d| / |d|
  // Modified Newton (NewtonSettings::modifiedNewton): whether the iteration's step solved with a
  // tangent evaluated at its start (false: with the last factored one, reused), and epsilon of
  // the step the reused tangent gives from the iteration's result, NaN when not computed (a
  // modified solve that ends there converged on it, see NewtonSettings).
  bool newTangent = true;
  double reusedTangentUpdate = std::numeric_limits<double>::quiet_NaN();
};

struct SolveReport {
  bool converged = false;
  std::string failure;                 // why it failed: empty when converged
  std::vector<NewtonIteration> iterations;
  double initialResidualNorm = 0;
  double linearSolveSeconds = 0;       // time inside linear solves (setup + solve)
  double evaluateSeconds = 0;          // time inside NonlinearProblem::evaluate
};

struct NewtonSettings {
  int maxIterations = 30;
  double relativeUpdateTolerance = 1e-8;  // epsilon = |delta d| / |d| (the paper's measure; d total)
  // On |R|_2 relative to the problem's force scale (NonlinearProblem::residualScale).
  double residualTolerance = 1e-6;
  std::string linearSolver = "default";   // "default", "banded", "klu2", "gmres"
  bool lineSearchFallback = true;         // retry a failed full-Newton solve with backtracking
  // Modified Newton: after a solve's first iteration the residual is evaluated alone, and the last
  // factored tangent solves for the next step. That step is taken while it contracts (at most a
  // tenth of the step before it), else a new tangent is evaluated and factored there. The solve
  // converges as in full Newton, or when |R| meets its limit and the reused tangent's step from the
  // current iterate, over 1 - its contraction theta (|step| / |step before|), meets the
  // relative-update tolerance: that bounds the iterate's error as Newton's next step would tell it,
  // without the tangent that step needs.
  bool modifiedNewton = false;
};

}  // namespace pipelay
