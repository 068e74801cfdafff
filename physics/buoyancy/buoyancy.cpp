#include "buoyancy/buoyancy.h"

#include <algorithm>

#include "dual.h"
#include "submersion.h"
#include "waves/wave_field.h"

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

Vector12d elementBuoyancy(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                          const Eigen::Vector3d& axis1, const Eigen::Vector3d& axis2, double qb,
                          double surface, bool firstIsEnd, bool lastIsEnd,
                          const BuoyancyOptions& options, Matrix12d* dF, double restLength) {
  if (dF)
    return buoyancy<12>(x1, x2, axis1, axis2, qb, surface, firstIsEnd, lastIsEnd, options, dF,
                        restLength);
  return buoyancy<0>(x1, x2, axis1, axis2, qb, surface, firstIsEnd, lastIsEnd, options, nullptr,
                     restLength);
}

Buoyancy::Buoyancy(const ModuleParameters& p, const Model& model)
    : lineStart_(model.nodeCount(), 0), lineEnd_(model.nodeCount(), 0) {
  options_.moments = p.boolean("moments");
  options_.areaMismatch = p.boolean("area_mismatch");
  options_.cappedEnds = p.boolean("capped_ends");
  options_.effectiveTension = p.string("model") == "effective_tension";
  for (const Line& line : model.lines) {
    lineStart_[line.firstNode] = 1;
    lineEnd_[line.lastNode] = 1;
  }
}

void Buoyancy::addContributions(const EvaluationContext& c, ContributionSink& sink) const {
  const Environment& env = c.environment;
  for (int e : c.elements) {
    const BeamElement& element = c.model.elements[e];
    const PipeSection& s = c.model.sections[element.section];
    const double qb = c.loadFactor * env.gravity *
                      (s.outerArea() * env.waterDensity - s.innerArea() * s.contentsDensity);
    const int a = element.node[0], b = element.node[1];
    const Eigen::Vector3d axisA = c.configuration.rotation[a] * Eigen::Vector3d::UnitX();
    const Eigen::Vector3d axisB = c.configuration.rotation[b] * Eigen::Vector3d::UnitX();
    Matrix12d dF;
    // The surface over the element's middle: the wave's when the scene has waves (the pressure
    // is hydrostatic below it; the wave's dynamic pressure is Morison's Froude-Krylov term).
    const Eigen::Vector3d middle = 0.5 * (c.configuration.position[a] + c.configuration.position[b]);
    const double surface = surfaceOverElement(c, e, middle);
    const Vector12d F = elementBuoyancy(c.configuration.position[a], c.configuration.position[b],
                                        axisA, axisB, qb, surface, lineStart_[a] != 0,
                                        lineEnd_[b] != 0, options_,
                                        sink.wantsTangent() ? &dF : nullptr, element.restLength);
    // The residual carries -F_ext.
    const Vector12d residual = -F;
    const Matrix12d tangent = -dF;
    sink.addPair(a, b, residual, sink.wantsTangent() ? &tangent : nullptr);
  }
}

void Buoyancy::addElementResults(const EvaluationContext& c, ElementResults& results) const {
  const auto wall = std::find(results.names.begin(), results.names.end(), "wall tension");
  if (wall == results.names.end()) return;  // no beam, no tension to correct
  std::vector<double>& tension = results.values[wall - results.names.begin()];
  const auto strainColumn = std::find(results.names.begin(), results.names.end(), "strain");
  std::vector<double>* strain =
      strainColumn == results.names.end() ? nullptr : &results.values[strainColumn - results.names.begin()];
  std::vector<double> effective(tension.size());
  const Environment& env = c.environment;
  for (int e : c.elements) {
    const BeamElement& element = c.model.elements[e];
    const PipeSection& s = c.model.sections[element.section];
    const double zMid = 0.5 * (c.configuration.position[element.node[0]].z() +
                               c.configuration.position[element.node[1]].z());
    const double depth = std::max(0.0, env.surfaceLevel - zMid);
    const double qb = env.gravity * (s.outerArea() * env.waterDensity - s.innerArea() * s.contentsDensity);
    if (options_.effectiveTension) {  // the beam carries the effective tension
      effective[e] = tension[e];
      tension[e] -= qb * depth;
      if (strain) (*strain)[e] -= qb * depth / s.EA;  // the wall's strain
    } else {
      effective[e] = tension[e] + qb * depth;
    }
  }
  results.addColumn("effective tension", "N", effective);
}

}  // namespace pipelay
