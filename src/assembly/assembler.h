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

// Cache-line aligned: StaticProblem fills two of them on two threads at once, and the totals each
// updates at every contribution must not share a line with the other's fields.
class alignas(64) Assembler : public ContributionSink {
 public:
  explicit Assembler(const DofMap& map);
  // Zeroes the outputs and directs the following contributions into them. jacobian may be null.
  // rotationTangent: T(dtheta) per overlap node (used only with a Jacobian; null means identity;
  // it must stay unchanged until finish()).
  void start(double* residual, double* jacobian, const std::vector<Eigen::Matrix3d>* rotationTangent);
  // Adds what `other` has gathered since its start() (into outputs of the same shape: both or
  // neither with a Jacobian) to this one's outputs: the share of an evaluation gathered on another
  // thread. Before finish(), which T must see the sum for, unless `other` is finished too.
  void add(const Assembler& other);
  // Once every contribution is in: the rotation columns of the Jacobian times T (contributions are
  // summed with respect to spins first, so T multiplies each block once, not once per module).
  void finish();

  void addPair(int nodeA, int nodeB, const Vector12d& residual, const Matrix12d* tangent) override;
  void addNode(int node, const Vector6d& residual, const Matrix6d* tangent) override;
  bool wantsTangent() const override { return jacobian_ != nullptr; }
  void addRoundOff(int node, double force) override;
  void addNodeMass(int node, const Eigen::Matrix3d& mass) override;
  // Since start(), for the owned rows: the sum of squared norms of every contribution (the forces
  // in play, before internal and external forces cancel) and of the round-off the modules declared.
  NonlinearProblem::ResidualScale residualScale() const { return scale_; }
  // Since start(): the translational mass the modules added (addNodeMass), kg, per owned node;
  // empty when they added none.
  const std::vector<Eigen::Matrix3d>& addedMass() const { return addedMass_; }

 private:
  using RowMajor6d = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
  // Adds the 6x6 block at `tangent` (row-major, ld values from one row to the next) into Jacobian
  // block k of owned row r.
  void addBlock(int r, int k, const double* tangent, int ld);

  const DofMap& map_;
  std::vector<char> identityTangent_;  // per overlap node: T is exactly the identity
  double* residual_ = nullptr;
  double* jacobian_ = nullptr;
  const std::vector<Eigen::Matrix3d>* rotationTangent_ = nullptr;
  NonlinearProblem::ResidualScale scale_;
  std::vector<Eigen::Matrix3d> addedMass_;
};

}  // namespace pipelay
