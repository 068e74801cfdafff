// How much of a uniform load on an element its nodes get when only part of the element is under
// water (formulation.md §3, (23)-(26)): force factors b1, b2 (fractions of q L) and moment factors
// bm1, bm2 (fractions of q L^2) of the load on the wet part. h_i: node i's depth below the surface,
// positive under water. Fully wet: 1/2, 1/2, 1/12, -1/12; fully dry: 0. With one node wet they are
// polynomials of the wet fraction hbar = h_wet / (h_wet - h_dry), mirrored when the wet node is
// node 2, and continuous at both ends. Buoyancy and Morison share them: the analytic loads the
// plain-number version with its slopes, their dual-number oracles the templated one.
#pragma once

#include "dual.h"

namespace pipelay {

template <int N>
struct SubmersionFactors {
  Dual<N> b1, b2, bm1, bm2;
};

template <int N>
SubmersionFactors<N> submersionFactors(const Dual<N>& h1, const Dual<N>& h2) {
  using D = Dual<N>;
  if (h1.v > 0 && h2.v > 0) return {D(0.5), D(0.5), D(1.0 / 12.0), D(-1.0 / 12.0)};
  if (h1.v <= 0 && h2.v <= 0) return {D(0.0), D(0.0), D(0.0), D(0.0)};
  const bool firstWet = h1.v > 0;
  const D hb = firstWet ? h1 / (h1 - h2) : h2 / (h2 - h1);
  const D hb2 = hb * hb, hb3 = hb2 * hb, hb4 = hb3 * hb;
  const D near = 0.5 * hb2;  // force factor of the dry node, b2 of (23)
  const D far = hb - near;   // force factor of the wet node
  const D wetMoment = 0.25 * hb4 - (2.0 / 3.0) * hb3 + 0.5 * hb2;
  const D dryMoment = 0.25 * hb4 - (1.0 / 3.0) * hb3;
  if (firstWet) return {far, near, wetMoment, dryMoment};
  return {near, far, -dryMoment, -wetMoment};
}

// The factors and their derivatives with respect to the depths: d[j] = d(factor)/dh_{j+1}. The
// values are those of submersionFactors, operation for operation.
struct SubmersionSlopes {
  double b1 = 0, b2 = 0, bm1 = 0, bm2 = 0;
  double db1[2] = {0, 0}, db2[2] = {0, 0}, dbm1[2] = {0, 0}, dbm2[2] = {0, 0};
};

inline SubmersionSlopes submersionSlopes(double h1, double h2) {
  SubmersionSlopes f;
  if (h1 > 0 && h2 > 0) {
    f.b1 = f.b2 = 0.5;
    f.bm1 = 1.0 / 12.0;
    f.bm2 = -1.0 / 12.0;
    return f;
  }
  if (h1 <= 0 && h2 <= 0) return f;
  const bool firstWet = h1 > 0;
  const double wet = firstWet ? h1 : h2, dry = firstWet ? h2 : h1;
  const double hb = wet / (wet - dry);
  const double hb2 = hb * hb, hb3 = hb2 * hb, hb4 = hb3 * hb;
  const double near = 0.5 * hb2, far = hb - near;
  const double wetMoment = 0.25 * hb4 - (2.0 / 3.0) * hb3 + 0.5 * hb2;
  const double dryMoment = 0.25 * hb4 - (1.0 / 3.0) * hb3;
  // d(hbar)/dh of node 1 and node 2.
  const double gap2 = (wet - dry) * (wet - dry);
  const double dWet = -dry / gap2, dDry = wet / gap2;
  const double dhb[2] = {firstWet ? dWet : dDry, firstWet ? dDry : dWet};
  // d/dhbar of near, far, wetMoment, dryMoment.
  const double dNear = hb, dFar = 1 - hb, dWetMoment = hb3 - 2 * hb2 + hb, dDryMoment = hb3 - hb2;
  if (firstWet) {
    f.b1 = far, f.b2 = near, f.bm1 = wetMoment, f.bm2 = dryMoment;
    for (int j = 0; j < 2; ++j)
      f.db1[j] = dFar * dhb[j], f.db2[j] = dNear * dhb[j], f.dbm1[j] = dWetMoment * dhb[j],
      f.dbm2[j] = dDryMoment * dhb[j];
  } else {
    f.b1 = near, f.b2 = far, f.bm1 = -dryMoment, f.bm2 = -wetMoment;
    for (int j = 0; j < 2; ++j)
      f.db1[j] = dNear * dhb[j], f.db2[j] = dFar * dhb[j], f.dbm1[j] = -dDryMoment * dhb[j],
      f.dbm2[j] = -dWetMoment * dhb[j];
  }
  return f;
}

}  // namespace pipelay
