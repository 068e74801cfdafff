#include "hydrodynamics/morison.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "submersion.h"
#include "vector3.h"

namespace pipelay {

namespace {

constexpr double kPi = 3.14159265358979323846;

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
  Eigen::Vector3d q;
  Eigen::Matrix3d dVr, dChord;
};

template <bool kDerivatives>
NodeLoad nodeLoad(const Eigen::Vector3d& e1, const Eigen::Vector3d& vr, const Eigen::Vector3d& aw,
                  const MorisonCoefficients& c, const Eigen::Matrix3d& P, double L) {
  const double rho = c.waterDensity, Dia = c.diameter, A = c.area();
  const double kd = 0.5 * rho * c.dragNormal * Dia, ka = rho * (1.0 + c.addedMass) * A;
  const double vt = dot3(vr, e1);
  const Eigen::Vector3d vrn = vr - vt * e1;
  const double n2 = dot3(vrn, vrn), r = n2 > 0 ? std::sqrt(n2) : 0.0;
  NodeLoad l;
  l.q = (kd * r) * vrn;
  const double kt = 0.5 * rho * c.dragTangential * kPi * Dia;
  if (c.dragTangential != 0) l.q += (kt * std::abs(vt) * vt) * e1;
  const double at = dot3(aw, e1);
  const Eigen::Vector3d awn = aw - at * e1;
  l.q = l.q + ka * awn;
  if constexpr (kDerivatives) {
    if (r > 0)
      l.dVr = (kd * r) * P + (kd / r) * vrn * vrn.transpose();
    else
      l.dVr.setZero();
    const double ktv = kt * std::abs(vt);  // 0 without skin friction
    const double toChord = -1.0 / L;
    l.dChord = ((ka * at - ktv * vt) * toChord) * P + (vt * toChord) * l.dVr;
    l.dChord += e1 * ((ka * toChord) * awn + ((kd * r - 2 * ktv) * toChord) * vrn).transpose();
    if (c.dragTangential != 0) l.dVr += (2 * ktv) * e1 * e1.transpose();
  }
  return l;
}

// elementMorison, the scheme of the header: returns F and, when kDerivatives, writes
// T = dF/dx + velocityFactor dF/dv over [du1 w1 du2 w2] (the spin columns zero) and, when dFdv
// is given, dF/dv alone. With c = x2 - x1, de1 = (P / L) dc, dL = e1^T dc,
// db/dx_j = -(db/dh_j) k^T:
//   dF_i  = q_i (L db_i + b_i dL) + b_i L dq_i,
//   dM_i  = m (L^2 dbm_i + 2 bm_i L dL) + bm_i L^2 (-~qbar de1 + ~e1 dqbar),  m = e1 x qbar,
//   dq_i  = dChord_i dc + dVr_i (G_v,i dx_i - dv_i) + k_a P G_a,i dx_i,
// where ~qbar P / L = (~qbar + m e1^T) / L.
// Flattened: at -O2 g++ calls Eigen's loops over these 3x3 matrices out of line otherwise
// (7 % more instructions with the derivatives, 20 % without).
template <bool kDerivatives>
[[gnu::flatten]] Vector12d morison(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                   const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                                   const WaterKinematics& w1, const WaterKinematics& w2,
                                   const MorisonCoefficients& c, double surface,
                                   double velocityFactor, Matrix12d* T, Matrix12d* dFdv) {
  Vector12d F = Vector12d::Zero();
  if constexpr (kDerivatives)
    if (dFdv) dFdv->setZero();
  const SubmersionSlopes f = submersionSlopes(surface - x1.z(), surface - x2.z());
  if (f.b1 == 0 && f.b2 == 0) {  // all dry
    if constexpr (kDerivatives) T->setZero();
    return F;
  }
  const Eigen::Vector3d chord = x2 - x1;
  const double L = std::sqrt(dot3(chord, chord));
  const Eigen::Vector3d e1 = (1.0 / L) * chord;
  Eigen::Matrix3d P;
  if constexpr (kDerivatives) P = Eigen::Matrix3d::Identity() - e1 * e1.transpose();
  const NodeLoad n[2] = {nodeLoad<kDerivatives>(e1, w1.velocity - v1, w1.acceleration, c, P, L),
                         nodeLoad<kDerivatives>(e1, w2.velocity - v2, w2.acceleration, c, P, L)};
  const Eigen::Vector3d qbar = 0.5 * (n[0].q + n[1].q);
  const Eigen::Vector3d moment = cross3(e1, qbar);
  const double b[2] = {f.b1, f.b2}, bm[2] = {f.bm1, f.bm2};
  for (int i = 0; i < 2; ++i) {
    F.segment<3>(6 * i) = (b[i] * L) * n[i].q;
    F.segment<3>(6 * i + 3) = (bm[i] * L * L) * moment;
  }
  if constexpr (!kDerivatives) return F;

  // The spin columns are zero; the translation columns are all written below.
  T->middleCols<3>(3).setZero();
  T->middleCols<3>(9).setZero();

  const double* db[2] = {f.db1, f.db2};
  const double* dbm[2] = {f.dbm1, f.dbm2};
  const WaterKinematics* water[2] = {&w1, &w2};
  const double ka = c.waterDensity * (1.0 + c.addedMass) * c.area();
  // dq_i/dx_j + velocityFactor dq_i/dv_j = sign_j dChord_i + [i = j] viaWater_i.
  Eigen::Matrix3d viaWater[2];
  for (int i = 0; i < 2; ++i) {
    // dVr (G_v - velocityFactor I) + k_a P G_a, in steps (cheaper than as one expression).
    const Eigen::Matrix3d& Ga = water[i]->accelerationGradient;
    const Eigen::RowVector3d axialGa = e1.transpose() * Ga;
    Eigen::Matrix3d& w = viaWater[i];
    Eigen::Matrix3d Gv = water[i]->velocityGradient;
    Gv.diagonal().array() -= velocityFactor;
    w.noalias() = n[i].dVr * Gv;
    w += ka * Ga;
    w -= (ka * e1) * axialGa;
  }
  // d(moment)/dc: through the axis, -~qbar P / L, and through qbar, ~e1 (dChord_1 + dChord_2) / 2.
  const Eigen::Matrix3d momentViaChord =
      crossColumns(e1, 0.5 * (n[0].dChord + n[1].dChord)) - (skew(qbar) + moment * e1.transpose()) / L;
  for (int j = 0; j < 2; ++j) {
    const double sign = j == 0 ? -1.0 : 1.0;  // dc/dx_j
    const Eigen::Matrix3d dMoment = sign * momentViaChord + crossColumns(e1, 0.5 * viaWater[j]);
    for (int i = 0; i < 2; ++i) {
      // d(b_i L)/dx_j and d(bm_i L^2)/dx_j as rows.
      Eigen::RowVector3d dbL = (b[i] * sign) * e1.transpose();
      dbL.z() -= L * db[i][j];
      Eigen::RowVector3d dbmL2 = (2 * bm[i] * L * sign) * e1.transpose();
      dbmL2.z() -= L * L * dbm[i][j];
      auto force = T->block<3, 3>(6 * i, 6 * j);
      force = n[i].q * dbL + (sign * b[i] * L) * n[i].dChord;
      if (i == j) force += (b[i] * L) * viaWater[i];
      T->block<3, 3>(6 * i + 3, 6 * j) = moment * dbmL2 + (bm[i] * L * L) * dMoment;
    }
    if (dFdv) {
      const Eigen::Matrix3d dMomentdV = crossColumns(e1, -0.5 * n[j].dVr);
      dFdv->block<3, 3>(6 * j, 6 * j) = -(b[j] * L) * n[j].dVr;
      for (int i = 0; i < 2; ++i) dFdv->block<3, 3>(6 * i + 3, 6 * j) = (bm[i] * L * L) * dMomentdV;
    }
  }
  return F;
}

}  // namespace

double MorisonCoefficients::area() const { return 0.25 * kPi * diameter * diameter; }

Eigen::Vector3d morisonLoadPerLength(const Eigen::Vector3d& e1, const Eigen::Vector3d& vRelative,
                                     const Eigen::Vector3d& aWater, const MorisonCoefficients& c) {
  return nodeLoad<false>(e1, vRelative, aWater, c, Eigen::Matrix3d(), 1.0).q;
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
