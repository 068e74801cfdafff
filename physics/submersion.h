// How much of a uniform load on an element its nodes get when only part of the element is under
// water (formulation.md §3, (23)-(26)): force factors b1, b2 (fractions of q L) and moment factors
// bm1, bm2 (fractions of q L^2) of the load on the wet part. h_i: node i's depth below the surface,
// positive under water. Fully wet: 1/2, 1/2, 1/12, -1/12; fully dry: 0. With one node wet they are
// polynomials of the wet fraction hbar = h_wet / (h_wet - h_dry), mirrored when the wet node is
// node 2, and continuous at both ends. Buoyancy and Morison share them.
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

}  // namespace pipelay
