#include "assembly/assembler.h"

#include <algorithm>

namespace pipelay {

Assembler::Assembler(const DofMap& map, int firstRow, int endRow)
    : map_(map), firstRow_(firstRow), endRow_(endRow),
      identityTangent_(map.graph.overlapCount(), 1),
      forceSquared_(map.graph.ownedCount(), 0.0), roundOffSquared_(map.graph.ownedCount(), 0.0) {}

void Assembler::start(double* residual, double* jacobian,
                      const std::vector<Eigen::Matrix3d>* rotationTangent) {
  residual_ = residual;
  jacobian_ = jacobian;
  rotationTangent_ = rotationTangent;
  std::fill(forceSquared_.begin() + firstRow_, forceSquared_.begin() + endRow_, 0.0);
  std::fill(roundOffSquared_.begin() + firstRow_, roundOffSquared_.begin() + endRow_, 0.0);
  if (massAdded_)
    std::fill(addedMass_.begin() + firstRow_, addedMass_.begin() + endRow_, Eigen::Matrix3d::Zero());
  massAdded_ = false;
  std::fill(residual + kDofPerNode * firstRow_, residual + kDofPerNode * endRow_, 0.0);
  if (!jacobian) return;
  const BlockGraph& g = map_.graph;
  std::fill(jacobian + 36 * static_cast<long>(g.rowStart[firstRow_]),
            jacobian + 36 * static_cast<long>(g.rowStart[endRow_]), 0.0);
  // Exact comparison: T(0) is built as I + 0 ~theta + 0 ~theta^2, which is exactly I.
  for (int k = 0; k < g.overlapCount(); ++k)
    identityTangent_[k] = !rotationTangent || (*rotationTangent)[k] == Eigen::Matrix3d::Identity();
}

void Assembler::addBlock(int r, int k, const double* tangent, int ld) {
  // Block k of row r in the point CSR values: row-major, one point row every 6 n_r values. Each
  // of the six rows is six contiguous values on both sides, added as one fixed-size vector (plain
  // loops stayed scalar: the compiler could not rule out that the two overlap).
  const BlockGraph& g = map_.graph;
  const int first = g.rowStart[r], stride = 6 * (g.rowStart[r + 1] - first);
  double* J = jacobian_ + 36 * static_cast<long>(first) + 6 * (k - first);
  for (int a = 0; a < 6; ++a)
    Eigen::Map<Vector6d>(J + a * stride) += Eigen::Map<const Vector6d>(tangent + a * ld);
}

void Assembler::finish() {
  if (!jacobian_ || !rotationTangent_) return;
  const BlockGraph& g = map_.graph;
  for (int r = firstRow_; r < endRow_; ++r) {
    const int first = g.rowStart[r], n = g.rowStart[r + 1] - first;
    for (int k = first; k < first + n; ++k) {
      const int column = g.columns[k];
      if (identityTangent_[column]) continue;
      Eigen::Map<RowMajor6d, 0, Eigen::OuterStride<>> J(
          jacobian_ + 36 * static_cast<long>(first) + 6 * (k - first), Eigen::OuterStride<>(6 * n));
      const Eigen::Matrix<double, 6, 3> spin = J.rightCols<3>();
      J.rightCols<3>() = spin * (*rotationTangent_)[column];
    }
  }
}

void Assembler::addPair(int nodeA, int nodeB, const Vector12d& residual, const Matrix12d* tangent) {
  addPairRows(nodeA, nodeB, residual, tangent, nullptr);
}

void Assembler::addPairSum(int nodeA, int nodeB, const Vector12d& residual,
                           const Matrix12d* tangent, const double squaredNorm[2]) {
  addPairRows(nodeA, nodeB, residual, tangent, squaredNorm);
}

void Assembler::addPairRows(int nodeA, int nodeB, const Vector12d& residual,
                            const Matrix12d* tangent, const double* squaredNorm) {
  // Row-major tangents (Matrix12d): block (i, j) starts at row 6 i, column 6 j, rows 12 apart.
  const int nodes[2] = {nodeA, nodeB};
  const bool withTangent = tangent && jacobian_;
  for (int i = 0; i < 2; ++i) {
    const int r = rowOf(nodes[i]);
    if (r < 0) continue;
    Eigen::Map<Vector6d>(residual_ + 6 * r) += residual.segment<6>(6 * i);
    forceSquared_[r] += squaredNorm ? squaredNorm[i] : residual.segment<6>(6 * i).squaredNorm();
    if (!withTangent) continue;
    for (int j = 0; j < 2; ++j) {
      const int k = map_.blockOf(r, map_.overlapIndex[nodes[j]]);
      addBlock(r, k, tangent->data() + 12 * 6 * i + 6 * j, 12);
    }
  }
}

void Assembler::addNode(int node, const Vector6d& residual, const Matrix6d* tangent) {
  const int r = rowOf(node);
  if (r < 0) return;
  Eigen::Map<Vector6d>(residual_ + 6 * r) += residual;
  forceSquared_[r] += residual.squaredNorm();
  if (!tangent || !jacobian_) return;
  const int column = map_.overlapIndex[node];
  const RowMajor6d K = *tangent;
  addBlock(r, map_.blockOf(r, column), K.data(), 6);
}

void Assembler::addRoundOff(int node, double force) {
  const int r = rowOf(node);
  if (r >= 0) roundOffSquared_[r] += force * force;
}

void Assembler::addNodeMass(int node, const Eigen::Matrix3d& mass) {
  const int r = rowOf(node);
  if (r < 0) return;
  // Allocated on first use: most evaluations (statics, modules without added mass) add none.
  if (addedMass_.empty()) addedMass_.assign(map_.graph.ownedCount(), Eigen::Matrix3d::Zero());
  addedMass_[r] += mass;
  massAdded_ = true;
}

}  // namespace pipelay
