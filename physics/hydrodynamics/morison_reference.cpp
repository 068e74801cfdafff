#include "hydrodynamics/morison_reference.h"

#include "dual.h"
#include "submersion.h"

namespace pipelay {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Variables of the duals: x1 (0-2), x2 (3-5), v1 (6-8), v2 (9-11); with N = 0 there are none
// (values alone, for the load without its derivatives).
constexpr int kX1 = 0, kX2 = 3, kV1 = 6, kV2 = 9;

template <int N>
Dual<N> absD(const Dual<N>& a) { return a.v < 0 ? -a : a; }

// |a| as a dual; at a = 0 the value and the gradient are 0, the derivative of |a| a there.
template <int N>
Dual<N> normD(const DualVector3<N>& a) {
  const Dual<N> n2 = dot(a, a);
  return n2.v > 0 ? sqrt(n2) : Dual<N>(0.0);
}

// value + G (x - x0), x the position variables at offset: the kinematics at a moved node.
template <int N>
DualVector3<N> affine(const Eigen::Vector3d& value, const Eigen::Matrix3d& G, int offset) {
  DualVector3<N> r(value);
  if constexpr (N > 0)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.c[i].g[offset + j] = G(i, j);
  return r;
}

// q of the header, on duals.
template <int N>
DualVector3<N> loadPerLength(const DualVector3<N>& e1, const DualVector3<N>& vr,
                             const DualVector3<N>& aw, const MorisonCoefficients& c) {
  using D = Dual<N>;
  using DV = DualVector3<N>;
  const double rho = c.waterDensity, Dia = c.diameter, A = c.area();
  const D vt = dot(vr, e1);
  const DV vrn = vr - vt * e1;
  DV q = (0.5 * rho * c.dragNormal * Dia * normD(vrn)) * vrn;
  if (c.dragTangential != 0)
    q += (0.5 * rho * c.dragTangential * kPi * Dia * absD(vt) * vt) * e1;
  const DV awn = aw - dot(aw, e1) * e1;
  return q + (rho * (1.0 + c.addedMass) * A) * awn;
}

// elementMorison on duals of N = 12 variables (the derivatives) or N = 0 (the load alone).
template <int N>
Vector12d morison(const Eigen::Vector3d& x1In, const Eigen::Vector3d& x2In,
                  const Eigen::Vector3d& v1In, const Eigen::Vector3d& v2In,
                  const WaterKinematics& w1, const WaterKinematics& w2,
                  const MorisonCoefficients& c, double surface, Matrix12d* dFdx,
                  Matrix12d* dFdv) {
  using D = Dual<N>;
  using DV = DualVector3<N>;
  const DV x1 = DV::perturbed(x1In, kX1), x2 = DV::perturbed(x2In, kX2);
  const DV v1 = DV::perturbed(v1In, kV1), v2 = DV::perturbed(v2In, kV2);
  const D h1 = surface - x1.c[2], h2 = surface - x2.c[2];
  const SubmersionFactors<N> f = submersionFactors(h1, h2);

  DV F[4];
  if (f.b1.v != 0 || f.b2.v != 0) {  // some of it is wet
    const DV chord = x2 - x1;
    const D L = sqrt(dot(chord, chord));
    const DV e1 = (D(1.0) / L) * chord;
    const DV q1 = loadPerLength(e1, affine<N>(w1.velocity, w1.velocityGradient, kX1) - v1,
                                affine<N>(w1.acceleration, w1.accelerationGradient, kX1), c);
    const DV q2 = loadPerLength(e1, affine<N>(w2.velocity, w2.velocityGradient, kX2) - v2,
                                affine<N>(w2.acceleration, w2.accelerationGradient, kX2), c);
    const DV moment = cross(e1, 0.5 * (q1 + q2));
    F[0] = (f.b1 * L) * q1;
    F[1] = (f.bm1 * L * L) * moment;
    F[2] = (f.b2 * L) * q2;
    F[3] = (f.bm2 * L * L) * moment;
  }

  Vector12d out;
  if constexpr (N > 0) {
    dFdx->setZero();
    dFdv->setZero();
  }
  for (int b = 0; b < 4; ++b)
    for (int i = 0; i < 3; ++i) {
      const int row = 3 * b + i;
      const D& Fi = F[b].c[i];
      out[row] = Fi.v;
      if constexpr (N > 0) {
        dFdx->template block<1, 3>(row, 0) = Fi.g.template segment<3>(kX1).transpose();
        dFdx->template block<1, 3>(row, 6) = Fi.g.template segment<3>(kX2).transpose();
        dFdv->template block<1, 3>(row, 0) = Fi.g.template segment<3>(kV1).transpose();
        dFdv->template block<1, 3>(row, 6) = Fi.g.template segment<3>(kV2).transpose();
      }
    }
  return out;
}

}  // namespace

Vector12d elementMorisonReference(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                  const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                                  const WaterKinematics& water1, const WaterKinematics& water2,
                                  const MorisonCoefficients& c, double surface, Matrix12d* dFdx,
                                  Matrix12d* dFdv) {
  if (!dFdx && !dFdv) return morison<0>(x1, x2, v1, v2, water1, water2, c, surface, nullptr, nullptr);
  Matrix12d scratch;
  return morison<12>(x1, x2, v1, v2, water1, water2, c, surface, dFdx ? dFdx : &scratch,
                     dFdv ? dFdv : &scratch);
}

}  // namespace pipelay
