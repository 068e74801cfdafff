// Dot and cross products of 3-vectors written out in index order, and ~v M column by column, for
// the element loads' hand-derived tangents. Index order because the loads' dual-number oracles
// (buoyancy_reference.cpp, morison_reference.cpp) sum in it: the forces then agree with them bit
// for bit. Eigen's cross product is the same expression; its dot product may sum in another order.
#pragma once

#include <Eigen/Dense>

namespace pipelay {

// For 3-vectors of any scalar (double, or Lanes for the kernels that evaluate eight elements at
// once) and any expression of them.
template <typename A, typename B>
inline typename A::Scalar dot3(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

template <typename A, typename B>
inline Eigen::Matrix<typename A::Scalar, 3, 1> cross3(const Eigen::MatrixBase<A>& a,
                                                       const Eigen::MatrixBase<B>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// ~v M: v crossed into every column of M (cheaper than the product with skew(v)).
template <typename V, typename M>
inline Eigen::Matrix<typename V::Scalar, 3, 3> crossColumns(const Eigen::MatrixBase<V>& v,
                                                            const Eigen::MatrixBase<M>& m) {
  Eigen::Matrix<typename V::Scalar, 3, 3> r;
  for (int j = 0; j < 3; ++j) r.col(j) = cross3(v, m.col(j));
  return r;
}

// q * UnitX, the first column of the triad of a unit quaternion (a pipe's axis), as Eigen's
// q * v computes it (v + w uv + vec x uv, uv = 2 vec x v) with the products of v's zeros left out.
inline Eigen::Vector3d firstAxis(const Eigen::Quaterniond& q) {
  const double x = q.x(), y = q.y(), z = q.z(), w = q.w();
  const double uv1 = z + z, uv2 = -(y + y);  // uv = (0, 2 z, -2 y)
  return {1.0 + (y * uv2 - z * uv1), w * uv1 - x * uv2, w * uv2 + x * uv1};
}

}  // namespace pipelay
