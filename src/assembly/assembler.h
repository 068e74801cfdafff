// Adds module contributions into this rank's residual rows and Jacobian values (the layout of
// BlockGraph). The solver iterates on increments [du, dtheta] per node, with the rotation increment
// composed onto the step's start triad, R = exp(~dtheta) R0; modules give tangents with respect to
// spins, so rotation columns are multiplied by the tangent operator T(dtheta) of that map here.
//
// This runs for every element of every module at every Newton iteration, so the per-block work is
// kept to the arithmetic: a block is found among its row's few blocks (three for a chain, inline),
// and T multiplies each block once, after all modules (skipped for nodes whose T is exactly the
// identity: dtheta = 0, the first iteration of every step). What remains is mostly memory traffic
// through the Jacobian values (86 MB at 10^5 elements, zeroed and then updated once per module).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "assembly/dof_map.h"
#include "module.h"

namespace pipelay {

// An assembler fills the owned rows [firstRow, endRow) of the outputs and ignores contributions to
// any other row: StaticProblem gives each of two threads half of the rows, both writing into the
// same residual and Jacobian (disjoint rows, so no locks and no sum of copies). Cache-line aligned:
// the fields one thread updates at every contribution must not share a line with the other's.
class alignas(64) Assembler : public ContributionSink {
 public:
  // Owned rows [firstRow, endRow) of `map`.
  Assembler(const DofMap& map, int firstRow, int endRow);
  // Zeroes this assembler's rows of the outputs and directs the following contributions into them.
  // jacobian may be null. rotationTangent: T(dtheta) per overlap node (used only with a Jacobian;
  // null means identity; it must stay unchanged until finish()).
  void start(double* residual, double* jacobian, const std::vector<Eigen::Matrix3d>* rotationTangent);
  // Once every contribution is in: the rotation columns of its rows of the Jacobian times T
  // (contributions are summed with respect to spins first, so T multiplies each block once, not
  // once per module).
  void finish();
  int firstRow() const { return firstRow_; }
  int endRow() const { return endRow_; }

  void addPair(int nodeA, int nodeB, const Vector12d& residual, const Matrix12d* tangent) override;
  // A sum of several contributions to one pair (ElementSums), with the sums of their squared
  // norms at each node (the force scale counts every contribution, not their sum).
  void addPairSum(int nodeA, int nodeB, const Vector12d& residual, const Matrix12d* tangent,
                  const double squaredNorm[2]);
  void addNode(int node, const Vector6d& residual, const Matrix6d* tangent) override;
  bool wantsTangent() const override { return jacobian_ != nullptr; }
  void addRoundOff(int node, double force) override;
  void addNodeMass(int node, const Eigen::Matrix3d& mass) override;
  // Since start(), for owned row r of this assembler: the sum of squared norms of every
  // contribution to it (the forces in play, before internal and external forces cancel) and of the
  // round-off the modules declared. Per row, so that the totals, summed row by row, do not depend
  // on how the rows were split between assemblers.
  double forceSquared(int r) const { return forceSquared_[r]; }
  double roundOffSquared(int r) const { return roundOffSquared_[r]; }
  // Since start(): the translational mass the modules added (addNodeMass), kg, at owned row r of
  // this assembler; null when they added none.
  const Eigen::Matrix3d* addedMass(int r) const { return massAdded_ ? &addedMass_[r] : nullptr; }

 private:
  using RowMajor6d = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
  // Adds the 6x6 block at `tangent` (row-major, ld values from one row to the next) into Jacobian
  // block k of owned row r.
  void addBlock(int r, int k, const double* tangent, int ld);
  // addPair and addPairSum: squaredNorm null means the residual's own.
  void addPairRows(int nodeA, int nodeB, const Vector12d& residual, const Matrix12d* tangent,
                   const double* squaredNorm);

  // The row of `node` when it is one of this assembler's, else -1.
  int rowOf(int node) const {
    const int r = map_.ownedIndex[node];
    return r >= firstRow_ && r < endRow_ ? r : -1;
  }

  const DofMap& map_;
  int firstRow_, endRow_;
  std::vector<char> identityTangent_;  // per overlap node: T is exactly the identity
  double* residual_ = nullptr;
  double* jacobian_ = nullptr;
  const std::vector<Eigen::Matrix3d>* rotationTangent_ = nullptr;
  std::vector<double> forceSquared_, roundOffSquared_;  // per owned row (this one's rows used)
  std::vector<Eigen::Matrix3d> addedMass_;              // likewise, allocated on first use
  bool massAdded_ = false;                              // since start()
};

}  // namespace pipelay
