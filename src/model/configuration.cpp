#include "model/configuration.h"

#include <algorithm>
#include <cmath>

#include "lanes.h"

namespace pipelay {

namespace {

// atan2(y, x) for y, x >= 0 (not both 0), eight at once: fdlibm's atan (s_atan.c) without its
// branches. With t = min / max in [0, 1], atan(t) is atan(1) + atan((t - 1) / (t + 1)) above
// tan(pi/8) and atan(t) below, the argument within fdlibm's 7/16 of its polynomial either way,
// and atan2 = pi/2 - atan(x / y) where y > x. Within 2 ulp of libm's (tests/configuration_test.cpp).
Lanes firstQuadrantAtan2(const Lanes& y, const Lanes& x) {
  constexpr double tanPiOver8 = 0.41421356237309503;
  constexpr double atanOneHi = 7.85398163397448278999e-01, atanOneLo = 3.06161699786838301793e-17;
  constexpr double piOver2Hi = 1.57079632679489655800e+00, piOver2Lo = 6.12323399573676603587e-17;
  const Lanes::Mask steep = x < y;
  const Lanes t = select(steep, x, y) / select(steep, y, x);
  const Lanes::Mask reduced = Lanes(tanPiOver8) < t;
  const Lanes u = select(reduced, (t - 1.0) / (t + 1.0), t);
  const Lanes z = u * u, w = z * z;
  const Lanes s1 =
      z * (3.33333333333329318027e-01 +
           w * (1.42857142725034663711e-01 +
                w * (9.09088713343650656196e-02 +
                     w * (6.66107313738753120669e-02 +
                          w * (4.97687799461593236017e-02 + w * 1.62858201153657823623e-02)))));
  const Lanes s2 = w * (-1.99999999998764832476e-01 +
                        w * (-1.11111104054623557880e-01 +
                             w * (-7.69187620504482999495e-02 +
                                  w * (-5.83357013379057348645e-02 + w * -3.65315727442169155270e-02))));
  const Lanes atanT = select(reduced, atanOneHi - ((u * (s1 + s2) - atanOneLo) - u), u - u * (s1 + s2));
  return select(steep, piOver2Hi - (atanT - piOver2Lo), atanT);
}

}  // namespace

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

void rotationVectorsBetween(int count, const Eigen::Quaterniond* q, const Eigen::Quaterniond* from,
                            Eigen::Vector3d* out) {
  for (int first = 0; first < count; first += Lanes::kCount) {
    const int n = std::min(Lanes::kCount, count - first);
    // a = q, b = from^-1 = conj(from) / |from|^2, quaternion i in lane i (the lanes from n on
    // repeat the first).
    Lanes a[4], b[4], norm2;
    for (int l = 0; l < Lanes::kCount; ++l) {
      const int i = first + (l < n ? l : 0);
      const Eigen::Vector4d qi = q[i].coeffs(), fi = from[i].coeffs();  // x, y, z, w
      for (int k = 0; k < 4; ++k) {
        a[k].set(l, qi[k]);
        b[k].set(l, k < 3 ? -fi[k] : fi[k]);
      }
      norm2.set(l, fi.squaredNorm());
    }
    for (Lanes& c : b) c = c / norm2;
    // p = a b (Eigen's order of terms), then the one of p and -p with w >= 0 (angle in [0, pi]).
    const Lanes& ax = a[0], &ay = a[1], &az = a[2], &aw = a[3];
    const Lanes& bx = b[0], &by = b[1], &bz = b[2], &bw = b[3];
    Lanes px = aw * bx + ax * bw + ay * bz - az * by;
    Lanes py = aw * by + ay * bw + az * bx - ax * bz;
    Lanes pz = aw * bz + az * bw + ax * by - ay * bx;
    Lanes pw = aw * bw - ax * bx - ay * by - az * bz;
    const Lanes::Mask flip = pw < Lanes(0.0);
    px = select(flip, -px, px);
    py = select(flip, -py, py);
    pz = select(flip, -pz, pz);
    pw = select(flip, -pw, pw);
    const Lanes s = sqrt(px * px + py * py + pz * pz);
    // As rotationVector: 2 v / w below 1e-8 (angle = 2 asin(s) ~ 2 s), else the angle over s.
    const Lanes scale = select(s < Lanes(1e-8), 2.0 / pw, 2.0 * firstQuadrantAtan2(s, pw) / s);
    for (int l = 0; l < n; ++l)
      out[first + l] = Eigen::Vector3d(scale[l] * px[l], scale[l] * py[l], scale[l] * pz[l]);
  }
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
