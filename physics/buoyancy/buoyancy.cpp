#include "buoyancy/buoyancy.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "lanes.h"
#include "submersion.h"
#include "vector3.h"
#include "waves/wave_field.h"

namespace pipelay {

namespace {

// The kernel over the scalar S: double for one element, Lanes (lanes.h) for eight, one per lane.
// What differs from element to element (wet or dry nodes, capped ends) enters as factors 0 or 1,
// which leave one element's values as the branches they replace did. Products in index order
// (vector3.h), as the dual-number oracle sums.
template <typename S>
struct Kernel {
  using Vector3 = Eigen::Matrix<S, 3, 1>;
  using Matrix3 = Eigen::Matrix<S, 3, 3>;
  using Vector12 = Eigen::Matrix<S, 12, 1>;
  using Matrix12 = Eigen::Matrix<S, 12, 12, Eigen::RowMajor>;

  struct Slopes {
    S b1, b2, bm1, bm2, db1[2], db2[2], dbm1[2], dbm2[2];
  };
  // One element's inputs besides its geometry. wet1, wet2, capped1, capped2: 1 or 0.
  struct Element {
    Vector3 x1, x2, t1, u1;
    S qb, h1, h2, wet1, wet2, capped1, capped2, restLength;
    Slopes f;
  };

  // Block (b, j) of the 12x12 derivative: force/moment block b = 0..3 of [F1 M1 F2 M2], variable
  // block j = 0..3 of [du1 w1 du2 w2].
  static Eigen::Block<Matrix12, 3, 3> block(Matrix12& m, int b, int j) {
    return m.template block<3, 3>(3 * b, 3 * j);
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
  static void distributedPressureDerivative(const Vector3& e1, const S& L, const S& Lq,
                                            bool lqIsLength, const Vector3& normal,
                                            const Vector3& momentAxis, const Slopes& f,
                                            const S& qb, const BuoyancyOptions& options,
                                            Matrix12& dF) {
    Matrix3 forceViaChord = Matrix3::Zero();  // dF/dc per q_b b_i L_q
    if (lqIsLength) forceViaChord = normal * (e1.transpose() / Lq);
    if (!options.effectiveTension)
      forceViaChord -= (e1.z() * (Matrix3::Identity() - e1 * e1.transpose()) +
                        e1 * normal.transpose()) / L;
    Matrix3 momentViaChord;  // dM/dc per q_b bm_i L_q^2
    momentViaChord << S(0), S(1), S(0), S(-1), S(0), S(0), S(0), S(0), S(0);  // -~k
    momentViaChord = (momentViaChord - momentAxis * e1.transpose()) / L;
    if (lqIsLength) momentViaChord += momentAxis * (2.0 * e1.transpose() / Lq);
    const S b[2] = {f.b1, f.b2}, bm[2] = {f.bm1, f.bm2};
    const S* db[2] = {f.db1, f.db2};
    const S* dbm[2] = {f.dbm1, f.dbm2};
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

  // The derivative of a node's pressure terms F_b2 + F_b3 + F_b4 into dF. At node 1 they add up
  // to P (e1 + g t) with P = q_b h, t the nodal axis and g = -1/C + [capped] + [mismatch] (1/C - 1),
  // C = t.e1; at node 2 to -P (e1 + g t) with t = u1. So, with dt = -~t dw (a spin w),
  // dC = t^T A dc + (t x e1)^T dw (A = P / L), dg = (1 - [mismatch]) dC / C^2:
  //   d(P (e1 + g t)) = (e1 + g t) dP + P (A dc + t dg + g dt),
  // dP = -q_b k^T dx where the node is wet, 0 where dry (wet = 0: P = 0 too, and the node adds
  // nothing). With the area mismatch (the default) g is a constant. sign: +1 at node 1, -1 at 2.
  static void nodalPressureDerivative(const Vector3& e1, const Matrix3& A, const Vector3& t,
                                      const S& P, const S& inverseC, const S& capped,
                                      bool areaMismatch, const S& qb, const S& wet, double sign,
                                      int node, Matrix12& dF) {
    const S g = -inverseC + capped + (areaMismatch ? inverseC - 1.0 : S(0.0));
    const S sP = sign * P;
    // d/dc of P (e1 + g t); dx1 = -dc, dx2 = +dc.
    Matrix3 viaChord = sP * A;
    Matrix3 viaSpin = (-sP * g) * skew(t);
    if (!areaMismatch) {
      const Vector3 tdg = (sP * inverseC * inverseC) * t;  // P t dg/dC
      viaChord += tdg * (A * t).transpose();
      viaSpin += tdg * cross3(t, e1).transpose();
    }
    block(dF, 2 * node, 0) -= viaChord;
    block(dF, 2 * node, 2) += viaChord;
    block(dF, 2 * node, 2 * node + 1) = viaSpin;
    // dP/dx_node = -q_b k^T.
    block(dF, 2 * node, 2 * node).col(2) -= (sign * qb * wet) * (e1 + g * t);
  }

  // elementBuoyancy; the derivative only when kTangent. Flattened: at -O2 g++ calls Eigen's loops
  // over the 3x3 blocks out of line otherwise (15 % more instructions with the tangent).
  template <bool kTangent>
  [[gnu::flatten]] static Vector12 buoyancy(const Element& x, const BuoyancyOptions& options,
                                            bool lqIsLength, Matrix12* dF) {
    using std::sqrt;
    const Vector3 chord = x.x2 - x.x1;
    const S L = sqrt(dot3(chord, chord));
    const Vector3 e1 = (1.0 / L) * chord;
    const Vector3 k(S(0), S(0), S(1));
    const S& qb = x.qb;
    const Slopes& f = x.f;

    // F_b1: q_b (k - (k.e1) e1) per metre on the wet part, i.e. q_bar e_n of (22) without dividing
    // by |k - (k.e1) e1| (so a vertical element is no special case); moments about e1 x e_n.
    // The effective-tension model takes the whole vertical q_b k per metre (see buoyancy.h).
    const Vector3 normal = options.effectiveTension ? k : Vector3(k - e1.z() * e1);
    const Vector3 momentAxis = cross3(e1, normal);
    // The effective-tension model loads the reference volume (a dead load, like gravity, so that
    // it does work only through the motion); the pressure model the current one.
    const S Lq = lqIsLength ? L : x.restLength;
    Vector12 F = Vector12::Zero();
    F.template segment<3>(0) = (qb * f.b1 * Lq) * normal;
    F.template segment<3>(6) = (qb * f.b2 * Lq) * normal;
    if (options.moments) {
      F.template segment<3>(3) = (qb * f.bm1 * Lq * Lq) * momentAxis;
      F.template segment<3>(9) = (qb * f.bm2 * Lq * Lq) * momentAxis;
    }
    if constexpr (kTangent) {
      // The spin columns: zero but for the pressure terms' blocks; the others all written here.
      dF->template middleCols<3>(3).setZero();
      dF->template middleCols<3>(9).setZero();
      distributedPressureDerivative(e1, L, Lq, lqIsLength, normal, momentAxis, f, qb, options, *dF);
    }

    if (options.effectiveTension) return F;
    // Pressure terms at the nodes, P = q_b h where the node is under water.
    const S P1 = qb * (x.wet1 * x.h1), P2 = qb * (x.wet2 * x.h2);
    const S inverseC1 = 1.0 / dot3(x.t1, e1), inverseC2 = 1.0 / dot3(x.u1, e1);
    // F_b2: the lateral surface of the element cut perpendicular to its nodal axes, against the
    // element cut perpendicular to its chord.
    F.template segment<3>(0) += P1 * (e1 - inverseC1 * x.t1);
    F.template segment<3>(6) += P2 * (inverseC2 * x.u1 - e1);
    // F_b3: capped pipe ends, faces of area A on the end node's axis.
    F.template segment<3>(0) += (x.capped1 * P1) * x.t1;
    F.template segment<3>(6) -= (x.capped2 * P2) * x.u1;
    // F_b4: the true end faces of the element, of area A / cos, against the assumed A.
    if (options.areaMismatch) {
      F.template segment<3>(0) += (P1 * (inverseC1 - 1.0)) * x.t1;
      F.template segment<3>(6) -= (P2 * (inverseC2 - 1.0)) * x.u1;
    }
    if constexpr (kTangent) {
      const Matrix3 A = (Matrix3::Identity() - e1 * e1.transpose()) / L;
      nodalPressureDerivative(e1, A, x.t1, P1, inverseC1, x.capped1, options.areaMismatch, qb,
                              x.wet1, 1.0, 0, *dF);
      nodalPressureDerivative(e1, A, x.u1, P2, inverseC2, x.capped2, options.areaMismatch, qb,
                              x.wet2, -1.0, 1, *dF);
    }
    return F;
  }
};

using One = Kernel<double>;

}  // namespace

Vector12d elementBuoyancy(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                          const Eigen::Vector3d& axis1, const Eigen::Vector3d& axis2, double qb,
                          double surface, bool firstIsEnd, bool lastIsEnd,
                          const BuoyancyOptions& options, Matrix12d* dF, double restLength) {
  const double h1 = surface - x1.z(), h2 = surface - x2.z();
  const SubmersionSlopes s = submersionSlopes(h1, h2);
  const One::Element x{x1, x2, axis1, axis2, qb, h1, h2, h1 > 0 ? 1.0 : 0.0, h2 > 0 ? 1.0 : 0.0,
                       options.cappedEnds && firstIsEnd ? 1.0 : 0.0,
                       options.cappedEnds && lastIsEnd ? 1.0 : 0.0, restLength,
                       {s.b1, s.b2, s.bm1, s.bm2, {s.db1[0], s.db1[1]}, {s.db2[0], s.db2[1]},
                        {s.dbm1[0], s.dbm1[1]}, {s.dbm2[0], s.dbm2[1]}}};
  const bool lqIsLength = !(options.effectiveTension && restLength > 0);
  if (dF) return One::buoyancy<true>(x, options, lqIsLength, dF);
  return One::buoyancy<false>(x, options, lqIsLength, nullptr);
}

void elementBuoyancies(int count, const BuoyancyElement* elements, const BuoyancyOptions& options,
                       Vector12Lanes& force, Matrix12Lanes* dF) {
  if (count < 1 || count > kBuoyancyLanes)
    throw std::invalid_argument("elementBuoyancies: 1 to 8 elements");
  static_assert(Lanes::kCount == kBuoyancyLanes);
  using Eight = Kernel<Lanes>;
  // Element l into lane l; the lanes from count on repeat the first element.
  Eight::Element x;
  for (int l = 0; l < Lanes::kCount; ++l) {
    const BuoyancyElement& e = elements[l < count ? l : 0];
    if (!(e.restLength > 0))
      throw std::invalid_argument("elementBuoyancies: every element needs its rest length");
    for (int i = 0; i < 3; ++i) {
      x.x1[i].set(l, e.x1[i]);
      x.x2[i].set(l, e.x2[i]);
      x.t1[i].set(l, e.axis1[i]);
      x.u1[i].set(l, e.axis2[i]);
    }
    const double h1 = e.surface - e.x1.z(), h2 = e.surface - e.x2.z();
    const SubmersionSlopes s = submersionSlopes(h1, h2);
    x.qb.set(l, e.qb);
    x.h1.set(l, h1);
    x.h2.set(l, h2);
    x.wet1.set(l, h1 > 0 ? 1.0 : 0.0);
    x.wet2.set(l, h2 > 0 ? 1.0 : 0.0);
    x.capped1.set(l, options.cappedEnds && e.firstIsEnd ? 1.0 : 0.0);
    x.capped2.set(l, options.cappedEnds && e.lastIsEnd ? 1.0 : 0.0);
    x.restLength.set(l, e.restLength);
    x.f.b1.set(l, s.b1);
    x.f.b2.set(l, s.b2);
    x.f.bm1.set(l, s.bm1);
    x.f.bm2.set(l, s.bm2);
    for (int j = 0; j < 2; ++j) {
      x.f.db1[j].set(l, s.db1[j]);
      x.f.db2[j].set(l, s.db2[j]);
      x.f.dbm1[j].set(l, s.dbm1[j]);
      x.f.dbm2[j].set(l, s.dbm2[j]);
    }
  }
  // With every rest length positive, the effective-tension model loads the rest length.
  const bool lqIsLength = !options.effectiveTension;
  force = dF ? Eight::buoyancy<true>(x, options, lqIsLength, dF)
             : Eight::buoyancy<false>(x, options, lqIsLength, nullptr);
}

void elementBuoyancies(int count, const BuoyancyElement* elements, const BuoyancyOptions& options,
                       Vector12d* force, Matrix12d* dF) {
  Vector12Lanes F;
  Matrix12Lanes T;
  elementBuoyancies(count, elements, options, F, dF ? &T : nullptr);
  ContributionSink::unpackPairs(count, F.data(), dF ? T.data() : nullptr, force, dF);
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
  // kBuoyancyLanes elements at a time, in their order (buoyancy.h).
  BuoyancyElement batch[kBuoyancyLanes];
  int nodeA[kBuoyancyLanes], nodeB[kBuoyancyLanes];
  Vector12Lanes residual;
  Matrix12Lanes K;
  const int count = static_cast<int>(c.elements.size());
  for (int first = 0; first < count; first += kBuoyancyLanes) {
    const int size = std::min(kBuoyancyLanes, count - first);
    for (int i = 0; i < size; ++i) {
      const int e = c.elements[first + i];
      const BeamElement& element = c.model.elements[e];
      if (element.section != section) {
        section = element.section;
        const PipeSection& s = c.model.sections[section];
        qb = c.loadFactor * env.gravity *
             (s.outerArea() * env.waterDensity - s.innerArea() * s.contentsDensity);
      }
      const int a = element.node[0], b = element.node[1];
      nodeA[i] = a;
      nodeB[i] = b;
      BuoyancyElement& x = batch[i];
      x.x1 = c.configuration.position[a];
      x.x2 = c.configuration.position[b];
      x.axis1 = firstAxis(c.configuration.rotation[a]);
      x.axis2 = firstAxis(c.configuration.rotation[b]);
      // The residual carries -F_ext. The force and its derivative are linear in q_b, every term a
      // product with it: the force of -q_b is -F_ext and its derivative, exactly (negating a
      // factor commutes with rounding).
      x.qb = -qb;
      // The surface over the element's middle: the wave's when the scene has waves (the pressure
      // is hydrostatic below it; the wave's dynamic pressure is Morison's Froude-Krylov term).
      x.surface = surfaceOverElement(c, e, 0.5 * (x.x1 + x.x2));
      x.firstIsEnd = lineStart_[a] != 0;
      x.lastIsEnd = lineEnd_[b] != 0;
      x.restLength = element.restLength;
    }
    elementBuoyancies(size, batch, options_, residual, tangent ? &K : nullptr);
    sink.addPairs(size, nodeA, nodeB, residual.data(), tangent ? K.data() : nullptr);
  }
}

void Buoyancy::addElementResults(const EvaluationContext& c, ElementResults& results) const {
  const auto column = [&](const char* name) {
    const auto it = std::find(results.names.begin(), results.names.end(), name);
    return it == results.names.end() ? -1 : static_cast<int>(it - results.names.begin());
  };
  const int wall = column("wall tension");
  if (wall < 0) return;  // no beam, no tension to correct
  const int strain = column("strain");
  const int effective = results.addColumn("effective tension", "N", c.model.elementCount());
  std::vector<double>& tension = results.values[wall];
  const Environment& env = c.environment;
  for (int e : c.elements) {
    const BeamElement& element = c.model.elements[e];
    const PipeSection& s = c.model.sections[element.section];
    const double zMid = 0.5 * (c.configuration.position[element.node[0]].z() +
                               c.configuration.position[element.node[1]].z());
    const double depth = std::max(0.0, env.surfaceLevel - zMid);
    const double qb = env.gravity * (s.outerArea() * env.waterDensity - s.innerArea() * s.contentsDensity);
    if (options_.effectiveTension) {  // the beam carries the effective tension
      results.values[effective][e] = tension[e];
      tension[e] -= qb * depth;
      if (strain >= 0) results.values[strain][e] -= qb * depth / s.EA;  // the wall's strain
    } else {
      results.values[effective][e] = tension[e] + qb * depth;
    }
  }
}

}  // namespace pipelay
