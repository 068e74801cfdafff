#include "buoyancy/buoyancy_reference.h"

#include "dual.h"
#include "submersion.h"

namespace pipelay {

namespace {

// The values of [F1 M1 F2 M2] and, when asked (N = 12), their derivatives.
template <int N>
Vector12d result(const DualVector3<N> (&F)[4], Matrix12d* dF) {
  Vector12d out;
  for (int b = 0; b < 4; ++b)
    for (int i = 0; i < 3; ++i) {
      out[3 * b + i] = F[b].c[i].v;
      if constexpr (N > 0) dF->row(3 * b + i) = F[b].c[i].g.transpose();
    }
  return out;
}

// elementBuoyancy on duals of N = 12 variables [du1 w1 du2 w2] (the tangent) or N = 0 (the force
// alone, with no derivative work at all).
template <int N>
Vector12d buoyancy(const Eigen::Vector3d& x1In, const Eigen::Vector3d& x2In,
                   const Eigen::Vector3d& axis1, const Eigen::Vector3d& axis2, double qb,
                   double surface, bool firstIsEnd, bool lastIsEnd, const BuoyancyOptions& options,
                   Matrix12d* dF, double restLength) {
  using D = Dual<N>;
  using DV = DualVector3<N>;
  const DV x1 = DV::perturbed(x1In, 0), x2 = DV::perturbed(x2In, 6);
  const DV t1 = DV::spun(axis1, 3), u1 = DV::spun(axis2, 9);
  const DV chord = x2 - x1;
  const D L = sqrt(dot(chord, chord));
  const DV e1 = (D(1.0) / L) * chord;
  const DV k(Eigen::Vector3d::UnitZ());
  const D h1 = surface - x1.c[2], h2 = surface - x2.c[2];

  // F_b1: q_b (k - (k.e1) e1) per metre on the wet part, i.e. q_bar e_n of (22) without dividing
  // by |k - (k.e1) e1| (so a vertical element is no special case); moments about e1 x e_n.
  const SubmersionFactors<N> f = submersionFactors(h1, h2);
  // The effective-tension model takes the whole vertical q_b k per metre (see buoyancy.h).
  const DV normal = options.effectiveTension ? k : k - e1.c[2] * e1;
  const DV momentAxis = cross(e1, normal);
  // The effective-tension model loads the reference volume (a dead load, like gravity, so that
  // it does work only through the motion); the pressure model the current one.
  const D Lq = options.effectiveTension && restLength > 0 ? D(restLength) : L;
  DV F[4] = {(qb * f.b1 * Lq) * normal, DV(), (qb * f.b2 * Lq) * normal, DV()};
  if (options.moments) {
    F[1] = (qb * f.bm1 * Lq * Lq) * momentAxis;
    F[3] = (qb * f.bm2 * Lq * Lq) * momentAxis;
  }

  if (options.effectiveTension) return result(F, dF);
  // Pressure terms at the nodes, P = q_b h where the node is under water.
  const D P1 = qb * max0(h1), P2 = qb * max0(h2);
  const D inverseC1 = D(1.0) / dot(t1, e1), inverseC2 = D(1.0) / dot(u1, e1);
  // F_b2: the lateral surface of the element cut perpendicular to its nodal axes, against the
  // element cut perpendicular to its chord.
  F[0] += P1 * (e1 - inverseC1 * t1);
  F[2] += P2 * (inverseC2 * u1 - e1);
  // F_b3: capped pipe ends, faces of area A on the end node's axis.
  if (options.cappedEnds && firstIsEnd) F[0] += P1 * t1;
  if (options.cappedEnds && lastIsEnd) F[2] -= P2 * u1;
  // F_b4: the true end faces of the element, of area A / cos, against the assumed A.
  if (options.areaMismatch) {
    F[0] += (P1 * (inverseC1 - 1.0)) * t1;
    F[2] -= (P2 * (inverseC2 - 1.0)) * u1;
  }

  return result(F, dF);
}

}  // namespace

Vector12d elementBuoyancyReference(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                   const Eigen::Vector3d& axis1, const Eigen::Vector3d& axis2,
                                   double qb, double surface, bool firstIsEnd, bool lastIsEnd,
                                   const BuoyancyOptions& options, Matrix12d* dF,
                                   double restLength) {
  if (dF)
    return buoyancy<12>(x1, x2, axis1, axis2, qb, surface, firstIsEnd, lastIsEnd, options, dF,
                        restLength);
  return buoyancy<0>(x1, x2, axis1, axis2, qb, surface, firstIsEnd, lastIsEnd, options, nullptr,
                     restLength);
}

}  // namespace pipelay
