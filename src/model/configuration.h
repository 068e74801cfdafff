// The evolving state of the structure: where every node is and how its triad is turned, plus the
// rates a dynamic stage needs. A checkpoint writes and reads exactly these arrays.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <vector>

#include "model/model.h"

namespace pipelay {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct Configuration {
  std::vector<Eigen::Vector3d> position;    // x per node, m
  std::vector<Eigen::Quaterniond> rotation;  // unit quaternion per node: triad = rotation matrix
  std::vector<Vector6d> velocity;            // [v, omega] per node (spatial angular velocity)
  std::vector<Vector6d> acceleration;        // [a, omega dot]
  double time = 0;

  static Configuration reference(const Model& model);
  int nodeCount() const { return static_cast<int>(position.size()); }
};

// Rodrigues' rotation: the rotation matrix of a rotation vector (axis times angle), exact and
// stable at small angles.
Eigen::Matrix3d rotationMatrix(const Eigen::Vector3d& rotationVector);
Eigen::Quaterniond rotationQuaternion(const Eigen::Vector3d& rotationVector);
// Inverse of rotationQuaternion: rotation vector with angle in [0, pi].
Eigen::Vector3d rotationVector(const Eigen::Quaterniond& q);
// out[i] = rotationVector(q[i] * from[i].inverse()) for i < count, to round-off (within 1e-15
// rad of it), eight at a time: the rotation of every node from its reference at each solve's start
// (StaticProblem::startDisplacement), where libm's atan2, one node at a time, cost 2 % of a J-lay
// time step.
void rotationVectorsBetween(int count, const Eigen::Quaterniond* q, const Eigen::Quaterniond* from,
                            Eigen::Vector3d* out);
// Tangent operator T(theta): the spin of exp(theta) under a change d theta is T(theta) d theta.
Eigen::Matrix3d rotationTangent(const Eigen::Vector3d& rotationVector);
// ~v, the cross-product matrix (~v x = v x x), of a 3-vector of any scalar (double, or Lanes for
// the kernels that evaluate eight elements at once) or any expression of one.
template <typename V>
Eigen::Matrix<typename V::Scalar, 3, 3> skew(const Eigen::MatrixBase<V>& v) {
  using S = typename V::Scalar;
  Eigen::Matrix<S, 3, 3> s;
  s << S(0), -v.z(), v.y(), v.z(), S(0), -v.x(), -v.y(), v.x(), S(0);
  return s;
}

}  // namespace pipelay
