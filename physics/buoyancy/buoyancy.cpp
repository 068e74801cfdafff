#include "buoyancy/buoyancy.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "submersion.h"
#include "vector3.h"
#include "waves/wave_field.h"

namespace pipelay {

namespace {

// Block (b, j) of the 12x12 derivative: force/moment block b = 0..3 of [F1 M1 F2 M2], variable
// block j = 0..3 of [du1 w1 du2 w2].
Eigen::Block<Matrix12d, 3, 3> block(Matrix12d& m, int b, int j) {
  return m.block<3, 3>(3 * b, 3 * j);
}

// The derivative of F_b1 (see buoyancy.h) into the translation columns of dF (all of them
// written). With c = x2 - x1, de1 = (P / L) dc (P = I - e1 e1^T), dL = e1^T dc and
// db/dx_j = -(db/dh_j) k^T:
//   F_i = q_b b_i L_q n,      dF_i = q_b n (L_q db_i + b_i dL_q) + q_b b_i L_q (dn/de1) de1,
//   M_i = q_b bm_i L_q^2 m,   dM_i = q_b m (L_q^2 dbm_i + 2 bm_i L_q dL_q) + q_b bm_i L_q^2 (dm/de1) de1,
// where n = k - e1_z e1 (dn/de1 = -(e1_z I + e1 k^T)) or k, and m = e1 x n = e1 x k
// (dm/de1 = -~k) in both models. L_q = L, or the rest length (a constant) in the effective-
// tension model. Since (e1_z I + e1 k^T) P = e1_z P + e1 n^T and ~k P = ~k + m e1^T, the chord
// parts are, per unit of sign(dc/dx_j) q_b b_i L_q and q_b bm_i L_q^2,
//   dF/dc = n e1^T / L_q [L_q = L] - (e1_z P + e1 n^T) / L [pressure model],
//   dM/dc = 2 m e1^T / L_q [L_q = L] - (~k + m e1^T) / L;
// the depths add to the z column.
void distributedPressureDerivative(const Eigen::Vector3d& e1, double L, double Lq, bool lqIsLength,
                                   const Eigen::Vector3d& normal, const Eigen::Vector3d& momentAxis,
                                   const SubmersionSlopes& f, double qb,
                                   const BuoyancyOptions& options, Matrix12d& dF) {
  Eigen::Matrix3d forceViaChord = Eigen::Matrix3d::Zero();  // dF/dc per q_b b_i L_q
  if (lqIsLength) forceViaChord = normal * (e1.transpose() / Lq);
  if (!options.effectiveTension)
    forceViaChord -= (e1.z() * (Eigen::Matrix3d::Identity() - e1 * e1.transpose()) +
                      e1 * normal.transpose()) / L;
  Eigen::Matrix3d momentViaChord;  // dM/dc per q_b bm_i L_q^2
  momentViaChord << 0, 1, 0, -1, 0, 0, 0, 0, 0;  // -~k
  momentViaChord = (momentViaChord - momentAxis * e1.transpose()) / L;
  if (lqIsLength) momentViaChord += momentAxis * (2 * e1.transpose() / Lq);
  const double b[2] = {f.b1, f.b2}, bm[2] = {f.bm1, f.bm2};
  const double* db[2] = {f.db1, f.db2};
  const double* dbm[2] = {f.dbm1, f.dbm2};
  for (int j = 0; j < 2; ++j) {  // d/dx_j
    const double sign = j == 0 ? -1.0 : 1.0;  // dc/dx_j
    for (int i = 0; i < 2; ++i) {
      block(dF, 2 * i, 2 * j) = (sign * qb * b[i] * Lq) * forceViaChord;
      block(dF, 2 * i, 2 * j).col(2) -= (qb * Lq * db[i][j]) * normal;
      if (options.moments) {
        block(dF, 2 * i + 1, 2 * j) = (sign * qb * bm[i] * Lq * Lq) * momentViaChord;
        block(dF, 2 * i + 1, 2 * j).col(2) -= (qb * Lq * Lq * dbm[i][j]) * momentAxis;
      } else {
        block(dF, 2 * i + 1, 2 * j).setZero();
      }
    }
  }
}

// The derivative of a node's pressure terms F_b2 + F_b3 + F_b4 into dF. At node 1 they add up to
// P (e1 + g t) with P = q_b h, t the nodal axis and g = -1/C + [capped] + [mismatch] (1/C - 1),
// C = t.e1; at node 2 to -P (e1 + g t) with t = u1. So, with dt = -~t dw (a spin w),
// dC = t^T A dc + (t x e1)^T dw (A = P / L), dg = (1 - [mismatch]) dC / C^2:
//   d(P (e1 + g t)) = (e1 + g t) dP + P (A dc + t dg + g dt).
// With the area mismatch (the default) g is a constant. sign: +1 at node 1, -1 at node 2.
void nodalPressureDerivative(const Eigen::Vector3d& e1, const Eigen::Matrix3d& A,
                             const Eigen::Vector3d& t, double P, double inverseC, bool capped,
                             bool areaMismatch, double qb, double sign, int node, Matrix12d& dF) {
  const double g = -inverseC + (capped ? 1.0 : 0.0) + (areaMismatch ? inverseC - 1.0 : 0.0);
  const double sP = sign * P;
  // d/dc of P (e1 + g t); dx1 = -dc, dx2 = +dc.
  Eigen::Matrix3d viaChord = sP * A;
  Eigen::Matrix3d viaSpin = (-sP * g) * skew(t);
  if (!areaMismatch) {
    const Eigen::Vector3d tdg = (sP * inverseC * inverseC) * t;  // P t dg/dC
    viaChord += tdg * (A * t).transpose();
    viaSpin += tdg * cross3(t, e1).transpose();
  }
  block(dF, 2 * node, 0) -= viaChord;
  block(dF, 2 * node, 2) += viaChord;
  block(dF, 2 * node, 2 * node + 1) = viaSpin;
  // dP/dx_node = -q_b k^T.
  block(dF, 2 * node, 2 * node).col(2) -= (sign * qb) * (e1 + g * t);
}

// elementBuoyancy; the derivative only when kTangent. Flattened: at -O2 g++ calls Eigen's loops
// over the 3x3 blocks out of line otherwise (15 % more instructions with the tangent).
template <bool kTangent>
[[gnu::flatten]] Vector12d buoyancy(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                    const Eigen::Vector3d& t1, const Eigen::Vector3d& u1, double qb,
                                    double surface, bool firstIsEnd, bool lastIsEnd,
                                    const BuoyancyOptions& options, Matrix12d* dF,
                                    double restLength) {
  const Eigen::Vector3d chord = x2 - x1;
  const double L = std::sqrt(dot3(chord, chord));
  const Eigen::Vector3d e1 = (1.0 / L) * chord;
  const Eigen::Vector3d k = Eigen::Vector3d::UnitZ();
  const double h1 = surface - x1.z(), h2 = surface - x2.z();

  // F_b1: q_b (k - (k.e1) e1) per metre on the wet part, i.e. q_bar e_n of (22) without dividing
  // by |k - (k.e1) e1| (so a vertical element is no special case); moments about e1 x e_n.
  const SubmersionSlopes f = submersionSlopes(h1, h2);
  // The effective-tension model takes the whole vertical q_b k per metre (see buoyancy.h).
  const Eigen::Vector3d normal = options.effectiveTension ? k : Eigen::Vector3d(k - e1.z() * e1);
  const Eigen::Vector3d momentAxis = cross3(e1, normal);
  // The effective-tension model loads the reference volume (a dead load, like gravity, so that
  // it does work only through the motion); the pressure model the current one.
  const bool lqIsLength = !(options.effectiveTension && restLength > 0);
  const double Lq = lqIsLength ? L : restLength;
  Vector12d F = Vector12d::Zero();
  F.segment<3>(0) = (qb * f.b1 * Lq) * normal;
  F.segment<3>(6) = (qb * f.b2 * Lq) * normal;
  if (options.moments) {
    F.segment<3>(3) = (qb * f.bm1 * Lq * Lq) * momentAxis;
    F.segment<3>(9) = (qb * f.bm2 * Lq * Lq) * momentAxis;
  }
  if constexpr (kTangent) {
    // The spin columns: zero but for the pressure terms' blocks; the others all written here.
    dF->middleCols<3>(3).setZero();
    dF->middleCols<3>(9).setZero();
    distributedPressureDerivative(e1, L, Lq, lqIsLength, normal, momentAxis, f, qb, options, *dF);
  }

  if (options.effectiveTension) return F;
  // Pressure terms at the nodes, P = q_b h where the node is under water.
  const double P1 = qb * std::max(h1, 0.0), P2 = qb * std::max(h2, 0.0);
  const double inverseC1 = 1.0 / dot3(t1, e1), inverseC2 = 1.0 / dot3(u1, e1);
  // F_b2: the lateral surface of the element cut perpendicular to its nodal axes, against the
  // element cut perpendicular to its chord.
  F.segment<3>(0) += P1 * (e1 - inverseC1 * t1);
  F.segment<3>(6) += P2 * (inverseC2 * u1 - e1);
  // F_b3: capped pipe ends, faces of area A on the end node's axis.
  const bool capped1 = options.cappedEnds && firstIsEnd, capped2 = options.cappedEnds && lastIsEnd;
  if (capped1) F.segment<3>(0) += P1 * t1;
  if (capped2) F.segment<3>(6) -= P2 * u1;
  // F_b4: the true end faces of the element, of area A / cos, against the assumed A.
  if (options.areaMismatch) {
    F.segment<3>(0) += (P1 * (inverseC1 - 1.0)) * t1;
    F.segment<3>(6) -= (P2 * (inverseC2 - 1.0)) * u1;
  }
  if constexpr (kTangent) {
    const Eigen::Matrix3d A = (Eigen::Matrix3d::Identity() - e1 * e1.transpose()) / L;
    if (h1 > 0)
      nodalPressureDerivative(e1, A, t1, P1, inverseC1, capped1, options.areaMismatch, qb, 1.0, 0,
                              *dF);
    if (h2 > 0)
      nodalPressureDerivative(e1, A, u1, P2, inverseC2, capped2, options.areaMismatch, qb, -1.0, 1,
                              *dF);
  }
  return F;
}

}  // namespace

Vector12d elementBuoyancy(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                          const Eigen::Vector3d& axis1, const Eigen::Vector3d& axis2, double qb,
                          double surface, bool firstIsEnd, bool lastIsEnd,
                          const BuoyancyOptions& options, Matrix12d* dF, double restLength) {
  if (dF)
    return buoyancy<true>(x1, x2, axis1, axis2, qb, surface, firstIsEnd, lastIsEnd, options, dF,
                          restLength);
  return buoyancy<false>(x1, x2, axis1, axis2, qb, surface, firstIsEnd, lastIsEnd, options,
                         nullptr, restLength);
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
  const bool tangent = sink.wantsTangent();
  int section = -1;  // q_b's section: the elements of a line share one
  double qb = 0;
  for (int e : c.elements) {
    const BeamElement& element = c.model.elements[e];
    if (element.section != section) {
      section = element.section;
      const PipeSection& s = c.model.sections[section];
      qb = c.loadFactor * env.gravity *
           (s.outerArea() * env.waterDensity - s.innerArea() * s.contentsDensity);
    }
    const int a = element.node[0], b = element.node[1];
    const Eigen::Vector3d axisA = firstAxis(c.configuration.rotation[a]);
    const Eigen::Vector3d axisB = firstAxis(c.configuration.rotation[b]);
    // The surface over the element's middle: the wave's when the scene has waves (the pressure
    // is hydrostatic below it; the wave's dynamic pressure is Morison's Froude-Krylov term).
    const Eigen::Vector3d middle = 0.5 * (c.configuration.position[a] + c.configuration.position[b]);
    const double surface = surfaceOverElement(c, e, middle);
    // The residual carries -F_ext. The force and its derivative are linear in q_b, every term a
    // product with it: the force of -q_b is -F_ext and its derivative, exactly (negating a factor
    // commutes with rounding).
    Matrix12d K;
    const Vector12d residual = elementBuoyancy(
        c.configuration.position[a], c.configuration.position[b], axisA, axisB, -qb, surface,
        lineStart_[a] != 0, lineEnd_[b] != 0, options_, tangent ? &K : nullptr,
        element.restLength);
    sink.addPair(a, b, residual, tangent ? &K : nullptr);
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
  results.addColumn("effective tension", "N", std::move(effective));
}

}  // namespace pipelay
