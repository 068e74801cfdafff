#include "model/configuration.h"

#include <cmath>

namespace pipelay {

Configuration Configuration::reference(const Model& model) {
  Configuration c;
  c.position = model.referencePosition;
  c.rotation = model.referenceRotation;
  c.velocity.assign(model.nodeCount(), Vector6d::Zero());
  c.acceleration.assign(model.nodeCount(), Vector6d::Zero());
  return c;
}

Eigen::Quaterniond rotationQuaternion(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  const double half = 0.5 * angle;
  double c, s;
  if (angle < 0.1) {
    // sin(a/2)/a and cos(a/2) by their Taylor series in h = a/2 to h^10: the omitted terms are
    // below 1e-24 of the result for h < 0.05, so both are exact to round-off, where the quotient
    // loses digits for small a, and without a call (a Newton iterate's rotation increments, at
    // every node in every evaluation, are far smaller than 0.1 rad).
    const double z = half * half;
    c = 1 + z * (-1.0 / 2 + z * (1.0 / 24 + z * (-1.0 / 720 + z * (1.0 / 40320 + z * (-1.0 / 3628800)))));
    s = 0.5 * (1 + z * (-1.0 / 6 + z * (1.0 / 120 + z * (-1.0 / 5040 + z * (1.0 / 362880 + z * (-1.0 / 39916800))))));
  } else {
    // One call for both (rotations are composed at every node in every evaluation).
    ::sincos(half, &s, &c);
    s /= angle;
  }
  return Eigen::Quaterniond(c, s * theta.x(), s * theta.y(), s * theta.z());
}

Eigen::Matrix3d rotationMatrix(const Eigen::Vector3d& theta) {
  return rotationQuaternion(theta).toRotationMatrix();
}

Eigen::Vector3d rotationVector(const Eigen::Quaterniond& qIn) {
  // q and -q are the same rotation: take the one with w >= 0 so the angle lies in [0, pi].
  Eigen::Quaterniond q = qIn.w() < 0 ? Eigen::Quaterniond(-qIn.coeffs()) : qIn;
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-8) return 2.0 * v / q.w();  // angle = 2 asin(s) ~ 2 s
  const double angle = 2.0 * std::atan2(s, q.w());
  return (angle / s) * v;
}

Eigen::Matrix3d rotationTangent(const Eigen::Vector3d& theta) {
  // d(exp(~theta)) = ~(T dtheta) exp(~theta) with
  // T = I + (1 - cos a)/a^2 ~theta + (a - sin a)/a^3 ~theta^2  (series below a = 1e-3).
  const double a = theta.norm();
  const Eigen::Matrix3d S = skew(theta);
  double c1, c2;
  if (a < 1e-3) {
    c1 = 0.5 - a * a / 24.0;
    c2 = 1.0 / 6.0 - a * a / 120.0;
  } else {
    c1 = (1.0 - std::cos(a)) / (a * a);
    c2 = (a - std::sin(a)) / (a * a * a);
  }
  return Eigen::Matrix3d::Identity() + c1 * S + c2 * S * S;
}

}  // namespace pipelay
