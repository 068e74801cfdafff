#include "hydrodynamics/morison.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "lanes.h"
#include "submersion.h"
#include "vector3.h"

namespace pipelay {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The kernel over the scalar S: double for one element, Lanes (lanes.h) for eight, one per lane.
// Products in index order (vector3.h), so that the loads agree with the dual-number oracle bit
// for bit on one element.
template <typename S>
struct Kernel {
  using Vector3 = Eigen::Matrix<S, 3, 1>;
  using RowVector3 = Eigen::Matrix<S, 1, 3>;
  using Matrix3 = Eigen::Matrix<S, 3, 3>;
  using Vector12 = Eigen::Matrix<S, 12, 1>;
  using Matrix12 = Eigen::Matrix<S, 12, 12, Eigen::RowMajor>;

  struct Coefficients {
    S waterDensity, diameter, dragNormal, addedMass, dragTangential;
    bool tangentialDrag;  // dragTangential != 0 (in any lane)
    S area() const { return 0.25 * kPi * diameter * diameter; }
  };
  struct Water {
    Vector3 velocity, acceleration;
    Matrix3 velocityGradient, accelerationGradient;
  };
  struct Slopes {
    S b1, b2, bm1, bm2, db1[2], db2[2], dbm1[2], dbm2[2];
  };

  // q of the header at one node and, when asked, its derivatives: dVr = dq/dv_r, and dChord =
  // dq/dc through the axis alone (e1 = c / |c|, c the chord). With n = v_rn, r = |n|, v_t = v_r.e1,
  // a_t = a_w.e1, P = I - e1 e1^T and de1 = (P / L) dc:
  //   d(|n| n) = (r P + n n^T / r) dn  on normal dn (0 at n = 0: |n| n is C^1 there),
  //   dn = P dv_r - (v_t I + e1 v_r^T) de1,   d(a_wn) = P da_w - (a_t I + e1 a_w^T) de1,
  //   d(|v_t| v_t e1) = 2 |v_t| e1 (e1^T dv_r + v_r^T de1) + |v_t| v_t de1,
  // and since e1^T P = 0 and P n = n, the axis terms times P / L collapse to
  //   dChord = -[(k_a a_t - k_t |v_t| v_t) P + v_t D + e1 (k_a a_wn + (k_d r - 2 k_t |v_t|) n)^T] / L
  // with D = k_d (r P + n n^T / r) the normal drag's damping.
  struct NodeLoad {
    Vector3 q;
    Matrix3 dVr, dChord;
  };

  template <bool kDerivatives>
  static NodeLoad nodeLoad(const Vector3& e1, const Vector3& vr, const Vector3& aw,
                           const Coefficients& c, const Matrix3& P, const S& L) {
    using std::abs;
    using std::sqrt;
    const S rho = c.waterDensity, Dia = c.diameter, A = c.area();
    const S kd = 0.5 * rho * c.dragNormal * Dia, ka = rho * (1.0 + c.addedMass) * A;
    const S vt = dot3(vr, e1);
    const Vector3 vrn = vr - vt * e1;
    const S n2 = dot3(vrn, vrn), r = positivePart(n2, sqrt(n2));
    NodeLoad l;
    l.q = (kd * r) * vrn;
    const S kt = 0.5 * rho * c.dragTangential * kPi * Dia;
    if (c.tangentialDrag) l.q += (kt * abs(vt) * vt) * e1;
    const S at = dot3(aw, e1);
    const Vector3 awn = aw - at * e1;
    l.q = l.q + ka * awn;
    if constexpr (kDerivatives) {
      // Where r = 0 (no normal relative velocity): zero, the drag's C^1 derivative there.
      l.dVr = (kd * r) * P + (kd / r) * vrn * vrn.transpose();
      for (int k = 0; k < 9; ++k) l.dVr.data()[k] = positivePart(r, l.dVr.data()[k]);
      const S ktv = kt * abs(vt);  // 0 without skin friction
      const S toChord = -1.0 / L;
      l.dChord = ((ka * at - ktv * vt) * toChord) * P + (vt * toChord) * l.dVr;
      l.dChord += e1 * ((ka * toChord) * awn + ((kd * r - 2.0 * ktv) * toChord) * vrn).transpose();
      if (c.tangentialDrag) l.dVr += (2.0 * ktv) * e1 * e1.transpose();
    }
    return l;
  }

  // value where test > 0, else 0.
  static double positivePart(double test, double value) { return test > 0 ? value : 0.0; }
  static Lanes positivePart(const Lanes& test, const Lanes& value) {
    return select(Lanes(0.0) < test, value, Lanes(0.0));
  }

  // elementMorison, the scheme of the header: returns F and, when kDerivatives, writes
  // T = dF/dx + velocityFactor dF/dv over [du1 w1 du2 w2] (the spin columns zero) and, when dFdv
  // is given, dF/dv alone. With c = x2 - x1, de1 = (P / L) dc, dL = e1^T dc,
  // db/dx_j = -(db/dh_j) k^T:
  //   dF_i  = q_i (L db_i + b_i dL) + b_i L dq_i,
  //   dM_i  = m (L^2 dbm_i + 2 bm_i L dL) + bm_i L^2 (-~qbar de1 + ~e1 dqbar),  m = e1 x qbar,
  //   dq_i  = dChord_i dc + dVr_i (G_v,i dx_i - dv_i) + k_a P G_a,i dx_i,
  // where ~qbar P / L = (~qbar + m e1^T) / L. A dry element (b = 0 and its slopes 0, f) gets
  // zeros: the caller returns them without calling for one element; in a batch its lane computes
  // them.
  // Flattened: at -O2 g++ calls Eigen's loops over these 3x3 matrices out of line otherwise
  // (7 % more instructions with the derivatives, 20 % without).
  template <bool kDerivatives>
  [[gnu::flatten]] static Vector12 morison(const Vector3& x1, const Vector3& x2, const Vector3& v1,
                                           const Vector3& v2, const Water& w1, const Water& w2,
                                           const Coefficients& c, const Slopes& f,
                                           const S& velocityFactor, Matrix12* T, Matrix12* dFdv) {
    using std::sqrt;
    Vector12 F = Vector12::Zero();
    if constexpr (kDerivatives)
      if (dFdv) dFdv->setZero();
    const Vector3 chord = x2 - x1;
    const S L = sqrt(dot3(chord, chord));
    const Vector3 e1 = (1.0 / L) * chord;
    Matrix3 P;
    if constexpr (kDerivatives) P = Matrix3::Identity() - e1 * e1.transpose();
    const NodeLoad n[2] = {nodeLoad<kDerivatives>(e1, w1.velocity - v1, w1.acceleration, c, P, L),
                           nodeLoad<kDerivatives>(e1, w2.velocity - v2, w2.acceleration, c, P, L)};
    const Vector3 qbar = 0.5 * (n[0].q + n[1].q);
    const Vector3 moment = cross3(e1, qbar);
    const S b[2] = {f.b1, f.b2}, bm[2] = {f.bm1, f.bm2};
    for (int i = 0; i < 2; ++i) {
      F.template segment<3>(6 * i) = (b[i] * L) * n[i].q;
      F.template segment<3>(6 * i + 3) = (bm[i] * L * L) * moment;
    }
    if constexpr (!kDerivatives) return F;

    // The spin columns are zero; the translation columns are all written below.
    T->template middleCols<3>(3).setZero();
    T->template middleCols<3>(9).setZero();

    const S* db[2] = {f.db1, f.db2};
    const S* dbm[2] = {f.dbm1, f.dbm2};
    const Water* water[2] = {&w1, &w2};
    const S ka = c.waterDensity * (1.0 + c.addedMass) * c.area();
    // dq_i/dx_j + velocityFactor dq_i/dv_j = sign_j dChord_i + [i = j] viaWater_i.
    Matrix3 viaWater[2];
    for (int i = 0; i < 2; ++i) {
      // dVr (G_v - velocityFactor I) + k_a P G_a, in steps (cheaper than as one expression).
      const Matrix3& Ga = water[i]->accelerationGradient;
      const RowVector3 axialGa = e1.transpose() * Ga;
      Matrix3& w = viaWater[i];
      Matrix3 Gv = water[i]->velocityGradient;
      Gv.diagonal().array() -= velocityFactor;
      w.noalias() = n[i].dVr * Gv;
      w += ka * Ga;
      w -= (ka * e1) * axialGa;
    }
    // d(moment)/dc: through the axis, -~qbar P / L, and through qbar, ~e1 (dChord_1 + dChord_2) / 2.
    const Matrix3 momentViaChord = crossColumns(e1, 0.5 * (n[0].dChord + n[1].dChord)) -
                                   (skew(qbar) + moment * e1.transpose()) / L;
    for (int j = 0; j < 2; ++j) {
      const double sign = j == 0 ? -1.0 : 1.0;  // dc/dx_j
      const Matrix3 dMoment = sign * momentViaChord + crossColumns(e1, 0.5 * viaWater[j]);
      for (int i = 0; i < 2; ++i) {
        // d(b_i L)/dx_j and d(bm_i L^2)/dx_j as rows.
        RowVector3 dbL = (b[i] * sign) * e1.transpose();
        dbL.z() -= L * db[i][j];
        RowVector3 dbmL2 = (2.0 * bm[i] * L * sign) * e1.transpose();
        dbmL2.z() -= L * L * dbm[i][j];
        auto force = T->template block<3, 3>(6 * i, 6 * j);
        force = n[i].q * dbL + (sign * b[i] * L) * n[i].dChord;
        if (i == j) force += (b[i] * L) * viaWater[i];
        T->template block<3, 3>(6 * i + 3, 6 * j) = moment * dbmL2 + (bm[i] * L * L) * dMoment;
      }
      if (dFdv) {
        const Matrix3 dMomentdV = crossColumns(e1, -0.5 * n[j].dVr);
        dFdv->template block<3, 3>(6 * j, 6 * j) = -(b[j] * L) * n[j].dVr;
        for (int i = 0; i < 2; ++i)
          dFdv->template block<3, 3>(6 * i + 3, 6 * j) = (bm[i] * L * L) * dMomentdV;
      }
    }
    return F;
  }
};

using One = Kernel<double>;

One::Coefficients coefficientsOf(const MorisonCoefficients& c) {
  return {c.waterDensity, c.diameter, c.dragNormal, c.addedMass, c.dragTangential,
          c.dragTangential != 0};
}

One::Water waterOf(const WaterKinematics& w) {
  return {w.velocity, w.acceleration, w.velocityGradient, w.accelerationGradient};
}

One::Slopes slopesOf(const SubmersionSlopes& f) {
  return {f.b1, f.b2, f.bm1, f.bm2, {f.db1[0], f.db1[1]}, {f.db2[0], f.db2[1]},
          {f.dbm1[0], f.dbm1[1]}, {f.dbm2[0], f.dbm2[1]}};
}

// One element: dry ones get their zeros without the kernel.
template <bool kDerivatives>
Vector12d morison(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2, const Eigen::Vector3d& v1,
                  const Eigen::Vector3d& v2, const WaterKinematics& w1, const WaterKinematics& w2,
                  const MorisonCoefficients& c, double surface, double velocityFactor,
                  Matrix12d* T, Matrix12d* dFdv) {
  const SubmersionSlopes f = submersionSlopes(surface - x1.z(), surface - x2.z());
  if (f.b1 == 0 && f.b2 == 0) {  // all dry
    if constexpr (kDerivatives) {
      T->setZero();
      if (dFdv) dFdv->setZero();
    }
    return Vector12d::Zero();
  }
  return One::morison<kDerivatives>(x1, x2, v1, v2, waterOf(w1), waterOf(w2), coefficientsOf(c),
                                    slopesOf(f), velocityFactor, T, dFdv);
}

}  // namespace

double MorisonCoefficients::area() const { return 0.25 * kPi * diameter * diameter; }

Eigen::Vector3d morisonLoadPerLength(const Eigen::Vector3d& e1, const Eigen::Vector3d& vRelative,
                                     const Eigen::Vector3d& aWater, const MorisonCoefficients& c) {
  return One::nodeLoad<false>(e1, vRelative, aWater, coefficientsOf(c), Eigen::Matrix3d(), 1.0).q;
}

Vector12d elementMorison(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                         const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                         const WaterKinematics& water1, const WaterKinematics& water2,
                         const MorisonCoefficients& c, double surface, Matrix12d* dFdx,
                         Matrix12d* dFdv) {
  if (!dFdx && !dFdv) return morison<false>(x1, x2, v1, v2, water1, water2, c, surface, 0, nullptr, nullptr);
  Matrix12d scratch;  // dF/dx when only dF/dv is asked for
  return morison<true>(x1, x2, v1, v2, water1, water2, c, surface, 0.0, dFdx ? dFdx : &scratch,
                       dFdv);
}

Vector12d elementMorisonResidual(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                 const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                                 const WaterKinematics& water1, const WaterKinematics& water2,
                                 const MorisonCoefficients& c, double surface,
                                 double velocityFactor, Matrix12d* K) {
  // The load and its derivatives are linear in the water's density, every term a product with it:
  // those of -rho are -F and -dF exactly (negating a factor commutes with rounding).
  MorisonCoefficients negated = c;
  negated.waterDensity = -c.waterDensity;
  if (!K) return morison<false>(x1, x2, v1, v2, water1, water2, negated, surface, 0, nullptr, nullptr);
  return morison<true>(x1, x2, v1, v2, water1, water2, negated, surface, velocityFactor, K, nullptr);
}

void elementMorisonResiduals(int count, const MorisonElement* elements, double velocityFactor,
                             Vector12Lanes& residual, Matrix12Lanes* K,
                             AddedMassBlocks* addedMass) {
  if (count < 1 || count > kMorisonLanes)
    throw std::invalid_argument("elementMorisonResiduals: 1 to 8 elements");
  static_assert(Lanes::kCount == kMorisonLanes);
  using Eight = Kernel<Lanes>;
  // Element l into lane l; the lanes from count on repeat the first element. The density negated
  // as in elementMorisonResidual.
  Eigen::Matrix<Lanes, 3, 1> x1, x2, v1, v2;
  Eight::Water w1, w2;
  Eight::Coefficients c;
  c.tangentialDrag = false;
  Eight::Slopes f;
  bool anyWet = false;
  // The gradients enter the tangent only.
  const auto packWater = [K](const WaterKinematics& from, int l, Eight::Water& to) {
    for (int i = 0; i < 3; ++i) {
      to.velocity[i].set(l, from.velocity[i]);
      to.acceleration[i].set(l, from.acceleration[i]);
    }
    for (int k = 0; k < 9 && K; ++k) {
      to.velocityGradient.data()[k].set(l, from.velocityGradient.data()[k]);
      to.accelerationGradient.data()[k].set(l, from.accelerationGradient.data()[k]);
    }
  };
  for (int l = 0; l < Lanes::kCount; ++l) {
    const MorisonElement& e = elements[l < count ? l : 0];
    for (int i = 0; i < 3; ++i) {
      x1[i].set(l, e.x1[i]);
      x2[i].set(l, e.x2[i]);
      v1[i].set(l, e.v1[i]);
      v2[i].set(l, e.v2[i]);
    }
    packWater(*e.water1, l, w1);
    packWater(*e.water2, l, w2);
    const MorisonCoefficients& k = e.coefficients;
    c.waterDensity.set(l, -k.waterDensity);
    c.diameter.set(l, k.diameter);
    c.dragNormal.set(l, k.dragNormal);
    c.addedMass.set(l, k.addedMass);
    c.dragTangential.set(l, k.dragTangential);
    c.tangentialDrag = c.tangentialDrag || k.dragTangential != 0;
    const SubmersionSlopes s = submersionSlopes(e.surface - e.x1.z(), e.surface - e.x2.z());
    anyWet = anyWet || s.b1 != 0 || s.b2 != 0;
    f.b1.set(l, s.b1);
    f.b2.set(l, s.b2);
    f.bm1.set(l, s.bm1);
    f.bm2.set(l, s.bm2);
    for (int j = 0; j < 2; ++j) {
      f.db1[j].set(l, s.db1[j]);
      f.db2[j].set(l, s.db2[j]);
      f.dbm1[j].set(l, s.dbm1[j]);
      f.dbm2[j].set(l, s.dbm2[j]);
    }
  }
  if (addedMass) {
    // rho C_a A L b_i (I - e1 e1^T) per node, as elementAddedMassBlocks (zero for a dry element:
    // b = 0). The density is the water's, not the residual's negated one.
    const Eigen::Matrix<Lanes, 3, 1> chord = x2 - x1;
    const Lanes L = sqrt(chord.squaredNorm());
    const Eigen::Matrix<Lanes, 3, 1> e1 = chord / L;
    Eigen::Matrix<Lanes, 3, 3> normal = -e1 * e1.transpose();
    normal.diagonal().array() += Lanes(1.0);
    const Lanes m = -c.waterDensity * c.addedMass * c.area() * L;
    const Eigen::Matrix<Lanes, 3, 3> blocks[2] = {(m * f.b1) * normal, (m * f.b2) * normal};
    double* to[Lanes::kCount];
    for (int n = 0; n < 2; ++n) {
      for (int l = 0; l < count; ++l) to[l] = (n == 0 ? addedMass[l].node1 : addedMass[l].node2).data();
      unpackLanes(blocks[n].data(), 9, count, to);
    }
  }
  if (!anyWet) {
    residual.setZero();
    if (K) K->setZero();
    return;
  }
  residual = K ? Eight::morison<true>(x1, x2, v1, v2, w1, w2, c, f, velocityFactor, K, nullptr)
               : Eight::morison<false>(x1, x2, v1, v2, w1, w2, c, f, 0.0, nullptr, nullptr);
}

void elementMorisonResiduals(int count, const MorisonElement* elements, double velocityFactor,
                             Vector12d* residual, Matrix12d* K) {
  Vector12Lanes F;
  Matrix12Lanes T;
  elementMorisonResiduals(count, elements, velocityFactor, F, K ? &T : nullptr);
  ContributionSink::unpackPairs(count, F.data(), K ? T.data() : nullptr, residual, K);
}

AddedMassBlocks elementAddedMassBlocks(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                       const MorisonCoefficients& c, double surface) {
  const SubmersionSlopes f = submersionSlopes(surface - x1.z(), surface - x2.z());
  if (f.b1 == 0 && f.b2 == 0) return {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
  const Eigen::Vector3d chord = x2 - x1;
  const double L = chord.norm();
  const Eigen::Vector3d e1 = chord / L;
  const Eigen::Matrix3d normal = Eigen::Matrix3d::Identity() - e1 * e1.transpose();
  const double m = c.waterDensity * c.addedMass * c.area() * L;
  return {m * f.b1 * normal, m * f.b2 * normal};
}

Matrix12d elementAddedMass(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                           const MorisonCoefficients& c, double surface) {
  const AddedMassBlocks blocks = elementAddedMassBlocks(x1, x2, c, surface);
  Matrix12d M = Matrix12d::Zero();
  M.block<3, 3>(0, 0) = blocks.node1;
  M.block<3, 3>(6, 6) = blocks.node2;
  return M;
}

// ---- CurrentProfile ----

CurrentProfile::CurrentProfile(std::vector<Point> points) : points_(std::move(points)) {
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (points_[i].depth < 0) throw std::invalid_argument("current profile: negative depth");
    if (i > 0 && !(points_[i].depth > points_[i - 1].depth))
      throw std::invalid_argument("current profile: depths must increase strictly");
  }
}

CurrentProfile CurrentProfile::uniform(double speed, double direction) {
  return CurrentProfile({{0.0, speed, direction}});
}

Eigen::Vector3d CurrentProfile::velocityAtDepth(double depth) const {
  if (points_.empty()) return Eigen::Vector3d::Zero();
  double speed, direction;
  if (depth <= points_.front().depth) {
    speed = points_.front().speed;
    direction = points_.front().direction;
  } else if (depth >= points_.back().depth) {
    speed = points_.back().speed;
    direction = points_.back().direction;
  } else {
    // The segment [i-1, i] holding depth.
    const auto it = std::upper_bound(points_.begin(), points_.end(), depth,
                                     [](double d, const Point& p) { return d < p.depth; });
    const Point& a = *(it - 1);
    const Point& b = *it;
    const double t = (depth - a.depth) / (b.depth - a.depth);
    speed = a.speed + t * (b.speed - a.speed);
    direction = a.direction + t * (b.direction - a.direction);
  }
  return {speed * std::cos(direction), speed * std::sin(direction), 0.0};
}

Eigen::Vector3d CurrentProfile::velocityAt(double z, double surfaceLevel) const {
  return velocityAtDepth(surfaceLevel - z);
}

Eigen::Matrix3d CurrentProfile::velocityGradientAt(double z, double surfaceLevel) const {
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  const double depth = surfaceLevel - z;
  if (points_.size() < 2 || depth < points_.front().depth || depth >= points_.back().depth)
    return G;
  const auto it = std::upper_bound(points_.begin(), points_.end(), depth,
                                   [](double d, const Point& p) { return d < p.depth; });
  const Point& a = *(it - 1);
  const Point& b = *it;
  const double t = (depth - a.depth) / (b.depth - a.depth);
  const double speed = a.speed + t * (b.speed - a.speed);
  const double direction = a.direction + t * (b.direction - a.direction);
  const double dSpeed = (b.speed - a.speed) / (b.depth - a.depth);  // per metre of depth
  const double dDirection = (b.direction - a.direction) / (b.depth - a.depth);
  const Eigen::Vector3d dDepth(dSpeed * std::cos(direction) - speed * std::sin(direction) * dDirection,
                               dSpeed * std::sin(direction) + speed * std::cos(direction) * dDirection,
                               0.0);
  G.col(2) = -dDepth;  // depth = surface - z
  return G;
}

}  // namespace pipelay
