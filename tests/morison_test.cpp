// Morison loads (formulation.md §4) against closed forms (current drag, Airy-wave inertia), against
// central differences of themselves, across the water surface; the added-mass matrix; the current
// profile.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <utility>

#include "hydrodynamics/morison.h"
#include "hydrodynamics/morison_reference.h"

namespace pipelay {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRho = 1025.0;

MorisonCoefficients coefficients(double cd = 1.2, double ca = 1.0, double ct = 0.0) {
  MorisonCoefficients c;
  c.waterDensity = kRho;
  c.diameter = 0.4;
  c.dragNormal = cd;
  c.addedMass = ca;
  c.dragTangential = ct;
  return c;
}

WaterKinematics still(const Eigen::Vector3d& velocity = Eigen::Vector3d::Zero()) {
  WaterKinematics w;
  w.velocity = velocity;
  return w;
}

Eigen::Vector3d sumOfForces(const Vector12d& F) { return F.segment<3>(0) + F.segment<3>(6); }

// A regular deep-water Airy wave travelling along +x (surface at z = 0), kinematics from the
// analytic expressions: u = w a e^{kz} cos(wt - kx), w = w a e^{kz} sin(wt - kx), accelerations
// their time derivatives, gradients their space derivatives; plus an optional current.
struct AiryWave {
  double amplitude = 1.5, k = 2 * kPi / 60.0, t = 0.0;
  CurrentProfile current;
  double omega() const { return std::sqrt(9.81 * k); }
  WaterKinematics at(const Eigen::Vector3d& x) const {
    const double w = omega(), e = std::exp(k * x.z()), th = w * t - k * x.x();
    const double c = std::cos(th), s = std::sin(th);
    WaterKinematics r;
    r.velocity = Eigen::Vector3d(w * amplitude * e * c, 0, w * amplitude * e * s);
    r.acceleration = Eigen::Vector3d(-w * w * amplitude * e * s, 0, w * w * amplitude * e * c);
    r.velocityGradient.row(0) << w * amplitude * e * k * s, 0, k * r.velocity.x();
    r.velocityGradient.row(2) << -w * amplitude * e * k * c, 0, k * r.velocity.z();
    r.accelerationGradient.row(0) << w * w * amplitude * e * k * c, 0, k * r.acceleration.x();
    r.accelerationGradient.row(2) << w * w * amplitude * e * k * s, 0, k * r.acceleration.z();
    r.velocity += current.velocityAt(x.z(), 0.0);
    r.velocityGradient += current.velocityGradientAt(x.z(), 0.0);
    return r;
  }
};

using Field = std::function<WaterKinematics(const Eigen::Vector3d&)>;

Vector12d loadAt(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2, const Eigen::Vector3d& v1,
                 const Eigen::Vector3d& v2, const Field& field, const MorisonCoefficients& c,
                 Matrix12d* dFdx = nullptr, Matrix12d* dFdv = nullptr) {
  return elementMorison(x1, x2, v1, v2, field(x1), field(x2), c, 0.0, dFdx, dFdv);
}

// Both derivatives against central differences (kinematics re-sampled at the moved nodes). The
// spin / angular-velocity columns must be exactly zero.
void expectDerivativesMatchCentralDifferences(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                              const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                                              const Field& field, const MorisonCoefficients& c,
                                              double hx, double hv, const std::string& label) {
  Matrix12d Kx, Kv;
  loadAt(x1, x2, v1, v2, field, c, &Kx, &Kv);
  ASSERT_TRUE(Kx.allFinite() && Kv.allFinite()) << label;
  const double scaleX = 1.0 + Kx.cwiseAbs().maxCoeff(), scaleV = 1.0 + Kv.cwiseAbs().maxCoeff();
  for (int j = 0; j < 12; ++j) {
    const int block = j / 3, axis = j % 3;
    if (block == 1 || block == 3) {
      EXPECT_EQ(Kx.col(j).norm(), 0.0) << label << " spin column " << j;
      EXPECT_EQ(Kv.col(j).norm(), 0.0) << label << " angular-velocity column " << j;
      continue;
    }
    const Eigen::Vector3d d = Eigen::Vector3d::Unit(axis);
    const bool first = block == 0;
    const Vector12d fdX =
        (loadAt(x1 + (first ? hx : 0) * d, x2 + (first ? 0 : hx) * d, v1, v2, field, c) -
         loadAt(x1 - (first ? hx : 0) * d, x2 - (first ? 0 : hx) * d, v1, v2, field, c)) /
        (2 * hx);
    const Vector12d fdV =
        (loadAt(x1, x2, v1 + (first ? hv : 0) * d, v2 + (first ? 0 : hv) * d, field, c) -
         loadAt(x1, x2, v1 - (first ? hv : 0) * d, v2 - (first ? 0 : hv) * d, field, c)) /
        (2 * hv);
    EXPECT_LT((fdX - Kx.col(j)).cwiseAbs().maxCoeff(), 1e-6 * scaleX) << label << " dF/dx col " << j;
    EXPECT_LT((fdV - Kv.col(j)).cwiseAbs().maxCoeff(), 1e-6 * scaleV) << label << " dF/dv col " << j;
  }
}

// ---- drag in a current ----

TEST(Morison, NormalCurrentOnFixedHorizontalPipeGivesDragTimesLength) {
  const MorisonCoefficients c = coefficients();
  const double L = 12.5, U = 1.3;
  const Eigen::Vector3d x1(3, -2, -40), x2 = x1 + Eigen::Vector3d(L, 0, 0);
  const Eigen::Vector3d current(0, U, 0), zero = Eigen::Vector3d::Zero();
  const Vector12d F = elementMorison(x1, x2, zero, zero, still(current), still(current), c, 0.0,
                                     nullptr, nullptr);
  const double perMetre = 0.5 * kRho * c.dragNormal * c.diameter * U * U;
  const Eigen::Vector3d total = sumOfForces(F);
  EXPECT_NEAR(total.y(), perMetre * L, 1e-12 * perMetre * L);
  EXPECT_NEAR(total.x(), 0.0, 1e-12 * perMetre * L);
  EXPECT_NEAR(total.z(), 0.0, 1e-12 * perMetre * L);
  EXPECT_NEAR(F[7], 0.5 * perMetre * L, 1e-12 * perMetre * L);  // half to each node
  // Moments of a uniform load: (L^2/12) e1 x q at node 1, the opposite at node 2.
  const Eigen::Vector3d M1 = L * L / 12.0 * Eigen::Vector3d::UnitX().cross(perMetre * current / U);
  EXPECT_LT((F.segment<3>(3) - M1).norm(), 1e-12 * M1.norm());
  EXPECT_LT((F.segment<3>(9) + M1).norm(), 1e-12 * M1.norm());
  // The per-metre function agrees.
  EXPECT_NEAR(morisonLoadPerLength(Eigen::Vector3d::UnitX(), current, zero, c).y(), perMetre,
              1e-12 * perMetre);
}

TEST(Morison, PipeMovingThroughStillWaterIsDraggedBack) {
  const MorisonCoefficients c = coefficients();
  const Eigen::Vector3d x1(0, 0, -10), x2(0, 8, -10), v(0.7, 0, -0.2);
  const Vector12d F = elementMorison(x1, x2, v, v, still(), still(), c, 0.0, nullptr, nullptr);
  const Eigen::Vector3d expected = -0.5 * kRho * c.dragNormal * c.diameter * v.norm() * v * 8.0;
  EXPECT_LT((sumOfForces(F) - expected).norm(), 1e-12 * expected.norm());
}

TEST(Morison, AxialCurrentGivesNoNormalDragAndTheTangentialFormulaWhenEnabled) {
  const double L = 9.0, U = 0.8;
  const Eigen::Vector3d e1 = Eigen::Vector3d(1, 2, -0.5).normalized();
  const Eigen::Vector3d x1(0, 0, -30), x2 = x1 + L * e1, zero = Eigen::Vector3d::Zero();
  for (double sign : {1.0, -1.0}) {
    const WaterKinematics w = still(sign * U * e1);
    const Vector12d none = elementMorison(x1, x2, zero, zero, w, w, coefficients(), 0.0, nullptr,
                                          nullptr);
    EXPECT_LT(none.norm(), 1e-12);
    const MorisonCoefficients c = coefficients(1.2, 1.0, 0.006);
    const Vector12d F = elementMorison(x1, x2, zero, zero, w, w, c, 0.0, nullptr, nullptr);
    // 1/2 rho C_t (pi D) |U| U per metre along the axis, on the wetted perimeter pi D.
    const Eigen::Vector3d expected =
        0.5 * kRho * c.dragTangential * kPi * c.diameter * U * U * L * sign * e1;
    EXPECT_LT((sumOfForces(F) - expected).norm(), 1e-12 * expected.norm());
    EXPECT_LT(F.segment<3>(3).norm(), 1e-12 * expected.norm());  // axial load: no moments
  }
}

TEST(Morison, InclinedPipeFeelsOnlyTheNormalComponent) {
  const MorisonCoefficients c = coefficients();
  const double L = 10.0, U = 1.1;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (double theta : {0.3, 0.9, 1.4}) {
    const Eigen::Vector3d e1(std::cos(theta), 0, std::sin(theta));
    const Eigen::Vector3d x1(0, 0, -50), x2 = x1 + L * e1;
    const WaterKinematics w = still(Eigen::Vector3d(U, 0, 0));
    const Vector12d F = elementMorison(x1, x2, zero, zero, w, w, c, 0.0, nullptr, nullptr);
    // v_rn = U (x - cos(theta) e1), |v_rn| = U sin(theta).
    const Eigen::Vector3d vrn = U * (Eigen::Vector3d::UnitX() - std::cos(theta) * e1);
    const Eigen::Vector3d expected = 0.5 * kRho * c.dragNormal * c.diameter * U * std::sin(theta) * vrn * L;
    const Eigen::Vector3d total = sumOfForces(F);
    EXPECT_LT((total - expected).norm(), 1e-12 * expected.norm()) << theta;
    EXPECT_NEAR(total.dot(e1), 0.0, 1e-12 * expected.norm()) << theta;
    EXPECT_NEAR(total.norm(), 0.5 * kRho * c.dragNormal * c.diameter * std::pow(U * std::sin(theta), 2) * L,
                1e-12 * expected.norm());
  }
}

// ---- inertia in an Airy wave ----

TEST(Morison, AiryWaveInertiaOnPipeAcrossTheWaveMatchesClosedForm) {
  // A still pipe along y: the water's acceleration (in x-z) is all normal. With C_d = 0 the load
  // is rho (1 + C_a) A a_w per metre: Froude-Krylov plus the water-acceleration added mass.
  const MorisonCoefficients c = coefficients(0.0, 0.8);
  const double A = 0.25 * kPi * c.diameter * c.diameter, L = 6.0;
  AiryWave wave;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (double t : {0.0, 1.7, 4.2})
    for (double x0 : {0.0, 13.0, 41.0})
      for (double z0 : {-3.0, -20.0}) {
        wave.t = t;
        const Eigen::Vector3d x1(x0, -0.5 * L, z0), x2(x0, 0.5 * L, z0);
        const Vector12d F =
            elementMorison(x1, x2, zero, zero, wave.at(x1), wave.at(x2), c, 0.0, nullptr, nullptr);
        const double w = wave.omega(), e = std::exp(wave.k * z0), th = w * t - wave.k * x0;
        const Eigen::Vector3d a(-w * w * wave.amplitude * e * std::sin(th), 0,
                                w * w * wave.amplitude * e * std::cos(th));
        const Eigen::Vector3d expected = kRho * (1 + c.addedMass) * A * a * L;
        EXPECT_LT((sumOfForces(F) - expected).norm(), 1e-12 * expected.norm());
        EXPECT_LT((F.segment<3>(0) - 0.5 * expected).norm(), 1e-12 * expected.norm());
      }
}

TEST(Morison, AiryWaveOnPipeAlongTheWaveKeepsOnlyVerticalDragAndInertia) {
  // Pipe along x: the horizontal particle motion is axial and drops out; each node gets half the
  // element's length times its own vertical drag and inertia.
  const MorisonCoefficients c = coefficients(1.0, 1.0);
  const double A = c.area(), L = 5.0;
  AiryWave wave;
  wave.t = 2.3;
  const Eigen::Vector3d x1(7, 1, -4), x2 = x1 + Eigen::Vector3d(L, 0, 0), zero = Eigen::Vector3d::Zero();
  const Vector12d F =
      elementMorison(x1, x2, zero, zero, wave.at(x1), wave.at(x2), c, 0.0, nullptr, nullptr);
  const double w = wave.omega(), e = std::exp(wave.k * x1.z());
  for (int node = 0; node < 2; ++node) {
    const double th = w * wave.t - wave.k * (node == 0 ? x1 : x2).x();
    const double vz = w * wave.amplitude * e * std::sin(th);
    const double az = w * w * wave.amplitude * e * std::cos(th);
    const double qz = 0.5 * kRho * c.dragNormal * c.diameter * std::abs(vz) * vz +
                      kRho * (1 + c.addedMass) * A * az;
    const Eigen::Vector3d Fn = F.segment<3>(6 * node);
    EXPECT_NEAR(Fn.z(), 0.5 * L * qz, 1e-12 * std::abs(L * qz)) << node;
    EXPECT_EQ(Fn.x(), 0.0);
    EXPECT_EQ(Fn.y(), 0.0);
  }
}

TEST(Morison, PipeMovingWithTheWaterFeelsOnlyFroudeKrylov) {
  // v = v_w, a = a_w: no drag, and the load minus the added-mass inertia M_a a leaves rho A a_wn.
  const MorisonCoefficients c = coefficients(1.2, 1.3);
  AiryWave wave;
  wave.t = 0.9;
  const double L = 4.0;
  const Eigen::Vector3d x1(3, -2, -6), x2 = x1 + L * Eigen::Vector3d(0.3, 1, 0.2).normalized();
  const WaterKinematics w1 = wave.at(x1), w2 = wave.at(x2);
  const Vector12d F =
      elementMorison(x1, x2, w1.velocity, w2.velocity, w1, w2, c, 0.0, nullptr, nullptr);
  Vector12d a = Vector12d::Zero();
  a.segment<3>(0) = w1.acceleration;
  a.segment<3>(6) = w2.acceleration;
  const Vector12d net = F - elementAddedMass(x1, x2, c, 0.0) * a;
  const Eigen::Vector3d e1 = (x2 - x1).normalized();
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - e1 * e1.transpose();
  EXPECT_LT((net.segment<3>(0) - 0.5 * L * kRho * c.area() * P * w1.acceleration).norm(), 1e-9);
  EXPECT_LT((net.segment<3>(6) - 0.5 * L * kRho * c.area() * P * w2.acceleration).norm(), 1e-9);
}

// ---- derivatives ----

TEST(Morison, DerivativesMatchCentralDifferencesSubmergedInWaveAndShearedCurrent) {
  AiryWave wave;
  wave.current = CurrentProfile({{0, 1.0, 0.2}, {30, 0.4, 0.9}});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 8; ++trial) {
    wave.t = 3 * (u(rng) + 1);
    const Eigen::Vector3d x1(20 * u(rng), 5 * u(rng), -12 + 4 * u(rng));
    const Eigen::Vector3d x2 = x1 + Eigen::Vector3d(6 + 2 * u(rng), 3 * u(rng), 3 * u(rng));
    const Eigen::Vector3d v1(u(rng), u(rng), u(rng)), v2(u(rng), u(rng), u(rng));
    const MorisonCoefficients c = coefficients(1.1, 0.9, trial % 2 ? 0.008 : 0.0);
    expectDerivativesMatchCentralDifferences(
        x1, x2, v1, v2, [&](const Eigen::Vector3d& x) { return wave.at(x); }, c, 1e-6, 1e-6,
        "trial " + std::to_string(trial));
  }
}

TEST(Morison, DerivativesMatchCentralDifferencesOnAnElementCutByTheSurface) {
  // One node wet, one dry, either way round: the wet fraction moves with the positions.
  AiryWave wave;
  wave.t = 1.1;
  const Field field = [&](const Eigen::Vector3d& x) { return wave.at(x); };
  const MorisonCoefficients c = coefficients(1.0, 1.0, 0.005);
  const Eigen::Vector3d v1(0.3, -0.2, 0.5), v2(-0.4, 0.1, 0.2);
  const Eigen::Vector3d wet(2, 0.5, -2.5), dry(9, -1, 0.8);
  expectDerivativesMatchCentralDifferences(wet, dry, v1, v2, field, c, 1e-6, 1e-6, "first wet");
  expectDerivativesMatchCentralDifferences(dry, wet, v1, v2, field, c, 1e-6, 1e-6, "second wet");
}

TEST(Morison, DerivativesMatchCentralDifferencesAtSmallRelativeVelocity) {
  // |v_rn| v_rn is C^1 but not C^2 at v_rn = 0: the states are ~1e-3 m/s away from it, the
  // velocity step 1e-7 m/s, so the differences never straddle the kink.
  const MorisonCoefficients c = coefficients(1.2, 1.0, 0.01);
  const Eigen::Vector3d current(0.5, 0.2, 0);
  const Field field = [&](const Eigen::Vector3d&) { return still(current); };
  const Eigen::Vector3d x1(0, 0, -20), x2(7, 1, -18);
  const Eigen::Vector3d v1 = current + Eigen::Vector3d(1e-3, -2e-3, 1.5e-3);
  const Eigen::Vector3d v2 = current + Eigen::Vector3d(-1.2e-3, 0.7e-3, 2e-3);
  expectDerivativesMatchCentralDifferences(x1, x2, v1, v2, field, c, 1e-7, 1e-7, "small v_r");
}

TEST(Morison, ZeroRelativeVelocityGivesZeroDragAndZeroDamping) {
  const MorisonCoefficients c = coefficients(1.2, 1.0, 0.01);
  const Eigen::Vector3d current(0.5, 0.2, 0);
  Matrix12d Kx, Kv;
  const Vector12d F = elementMorison(Eigen::Vector3d(0, 0, -5), Eigen::Vector3d(5, 0, -5), current,
                                     current, still(current), still(current), c, 0.0, &Kx, &Kv);
  EXPECT_EQ(F.norm(), 0.0);
  EXPECT_TRUE(Kx.allFinite() && Kv.allFinite());
  EXPECT_EQ(Kv.norm(), 0.0);  // d(|v| v)/dv = 0 at v = 0
}

TEST(Morison, VelocityDerivativeIsTheDragDampingOfTheLinearisedLaw) {
  // Fixed horizontal pipe along x, relative velocity v_r in the normal plane: the node-1 block of
  // -dF/dv is (L/2) 1/2 rho C_d D (|v_rn| P + v_rn v_rn^T / |v_rn|) restricted to the normal plane.
  const MorisonCoefficients c = coefficients();
  const Eigen::Vector3d vr(0, 0.6, -0.8), zero = Eigen::Vector3d::Zero();
  Matrix12d Kv;
  elementMorison(Eigen::Vector3d(0, 0, -9), Eigen::Vector3d(4, 0, -9), zero, zero, still(vr),
                 still(vr), c, 0.0, nullptr, &Kv);
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();
  P(0, 0) = 0;
  const Eigen::Matrix3d expected =
      2.0 * 0.5 * kRho * c.dragNormal * c.diameter * (vr.norm() * P + vr * vr.transpose() / vr.norm());
  EXPECT_LT((-Kv.block<3, 3>(0, 0) - expected).norm(), 1e-12 * expected.norm());
  EXPECT_EQ((Kv.block<3, 3>(0, 6).norm()), 0.0);  // node 1's force does not see node 2's velocity
}

TEST(Morison, LoadWithoutDerivativesEqualsTheDerivativeEvaluationsLoad) {
  // Without dFdx and dFdv the load is evaluated on values alone: the same arithmetic, so the same
  // numbers; submerged, cut by the surface either way, and dry.
  AiryWave wave;
  wave.t = 2.3;
  wave.current = CurrentProfile({{0, 1.0, 0.2}, {30, 0.4, 0.9}});
  const Field field = [&](const Eigen::Vector3d& x) { return wave.at(x); };
  const Eigen::Vector3d v1(0.3, -0.2, 0.5), v2(-0.4, 0.1, 0.2);
  const Eigen::Vector3d deep(2, 0.5, -12), wet(2, 0.5, -2.5), dry(9, -1, 0.8);
  const std::pair<Eigen::Vector3d, Eigen::Vector3d> elements[] = {
      {deep, wet}, {wet, dry}, {dry, wet}, {dry, dry + Eigen::Vector3d(5, 0, 0)}};
  for (double ct : {0.0, 0.006})
    for (const auto& [x1, x2] : elements) {
      const MorisonCoefficients c = coefficients(1.1, 0.9, ct);
      Matrix12d Kx, Kv;
      const Vector12d withDerivatives = loadAt(x1, x2, v1, v2, field, c, &Kx, &Kv);
      const double tolerance = 1e-15 * withDerivatives.cwiseAbs().maxCoeff();
      EXPECT_LE((loadAt(x1, x2, v1, v2, field, c) - withDerivatives).cwiseAbs().maxCoeff(), tolerance);
      // Only one of the two derivatives asked for: that one is the same too.
      Matrix12d onlyKx, onlyKv;
      EXPECT_LE((loadAt(x1, x2, v1, v2, field, c, &onlyKx) - withDerivatives).cwiseAbs().maxCoeff(),
                tolerance);
      loadAt(x1, x2, v1, v2, field, c, nullptr, &onlyKv);
      EXPECT_EQ(onlyKx, Kx);
      EXPECT_EQ(onlyKv, Kv);
    }
}

TEST(Morison, AnalyticDerivativesEqualTheDualNumberOraclesAtRandomStates) {
  // The analytic load and derivatives (morison.cpp) against the dual-number implementation
  // (morison_reference.cpp): the load to a few ulps, the derivatives to round-off. Random elements
  // and kinematics (gradients included) under water, cut by the surface either way, in air, with
  // and without skin friction, and with zero relative velocity at one node or both.
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto vector = [&](double scale) { return Eigen::Vector3d(scale * u(rng), scale * u(rng), scale * u(rng)); };
  const auto water = [&] {
    WaterKinematics w;
    w.velocity = vector(1.0);
    w.acceleration = vector(0.8);
    for (int j = 0; j < 3; ++j) {
      w.velocityGradient.col(j) = vector(0.1);
      w.accelerationGradient.col(j) = vector(0.1);
    }
    return w;
  };
  const double depths[][2] = {{-30, -25}, {-3, 2}, {4, -1.5}, {3, 5}, {-1, 0.0}};
  int trial = 0;
  for (const auto& z : depths)
    for (int still = 0; still < 3; ++still)  // 0: moving water; 1: v1 = v_w1; 2: both nodes
      for (double ct : {0.0, 0.007}) {
        const std::string label = "trial " + std::to_string(trial++);
        const Eigen::Vector3d x1(10 * u(rng), 2 * u(rng), z[0]);
        const Eigen::Vector3d x2 = x1 + Eigen::Vector3d(7 + u(rng), 2 * u(rng), z[1] - z[0]);
        const WaterKinematics w1 = water(), w2 = water();
        const Eigen::Vector3d v1 = still >= 1 ? w1.velocity : vector(0.5);
        const Eigen::Vector3d v2 = still >= 2 ? w2.velocity : vector(0.5);
        const MorisonCoefficients c = coefficients(1.1, 0.9, ct);
        Matrix12d Kx, Kv, refKx, refKv;
        const Vector12d F = elementMorison(x1, x2, v1, v2, w1, w2, c, 0.0, &Kx, &Kv);
        const Vector12d ref = elementMorisonReference(x1, x2, v1, v2, w1, w2, c, 0.0, &refKx, &refKv);
        // The same arithmetic, but the compiler may fuse multiply-adds (x86-64-v3) differently in
        // the three: equal to a few ulps of the largest component.
        const double scaleF = ref.cwiseAbs().maxCoeff();
        EXPECT_LE((F - ref).cwiseAbs().maxCoeff(), 1e-14 * scaleF) << label;
        const Vector12d residualOnly = elementMorison(x1, x2, v1, v2, w1, w2, c, 0.0, nullptr, nullptr);
        EXPECT_LE((residualOnly - ref).cwiseAbs().maxCoeff(), 1e-14 * scaleF) << label;
        const double scaleX = refKx.cwiseAbs().maxCoeff(), scaleV = refKv.cwiseAbs().maxCoeff();
        EXPECT_LE((Kx - refKx).cwiseAbs().maxCoeff(), 1e-13 * scaleX) << label;
        EXPECT_LE((Kv - refKv).cwiseAbs().maxCoeff(), 1e-13 * scaleV) << label;
        if (z[0] > 0 && z[1] > 0) {
          EXPECT_EQ(Kx.norm() + Kv.norm(), 0.0) << label;
        }
        // The module's form: -F (exactly) and -(dF/dx + velocityFactor dF/dv).
        const double velocityFactor = 13.7;
        Matrix12d K;
        EXPECT_EQ(elementMorisonResidual(x1, x2, v1, v2, w1, w2, c, 0.0, velocityFactor, &K), -F)
            << label;
        const Matrix12d expectedK = -(Kx + velocityFactor * Kv);
        EXPECT_LE((K - expectedK).cwiseAbs().maxCoeff(), 1e-13 * expectedK.cwiseAbs().maxCoeff())
            << label;
        EXPECT_EQ(elementMorisonResidual(x1, x2, v1, v2, w1, w2, c, 0.0, velocityFactor, nullptr), -F)
            << label;
        const AddedMassBlocks M = elementAddedMassBlocks(x1, x2, c, 0.0);
        const Matrix12d fullM = elementAddedMass(x1, x2, c, 0.0);
        EXPECT_EQ(Eigen::Matrix3d(fullM.block<3, 3>(0, 0)), M.node1) << label;
        EXPECT_EQ(Eigen::Matrix3d(fullM.block<3, 3>(6, 6)), M.node2) << label;
        Matrix12d rest = fullM;
        rest.block<3, 3>(0, 0).setZero();
        rest.block<3, 3>(6, 6).setZero();
        EXPECT_EQ(rest.norm(), 0.0) << label;
      }
}

TEST(Morison, EightAtOnceMatchOneAtATime) {
  // elementMorisonResiduals (what the hydrodynamics module calls) against elementMorisonResidual
  // for every batch size 1 to 8: the same operations per lane, so the same values to round-off
  // (the compiler may fuse differently; 1e-13 of the largest entry, as against the oracle above).
  // Side by side in one batch: elements under water, cut by the surface either way and in air,
  // with and without skin friction, of two diameters, some at zero relative velocity.
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto vector = [&](double scale) { return Eigen::Vector3d(scale * u(rng), scale * u(rng), scale * u(rng)); };
  const double depths[][2] = {{-30, -25}, {-3, 2}, {4, -1.5}, {3, 5}, {-1, 0.0}};
  WaterKinematics water[2 * kMorisonLanes];
  for (WaterKinematics& w : water) {
    w.velocity = vector(1.0);
    w.acceleration = vector(0.8);
    for (int j = 0; j < 3; ++j) {
      w.velocityGradient.col(j) = vector(0.1);
      w.accelerationGradient.col(j) = vector(0.1);
    }
  }
  const double velocityFactor = 13.7;
  int dry = 0;
  for (int count = 1; count <= kMorisonLanes; ++count)
    for (int trial = 0; trial < 6; ++trial) {
      MorisonElement batch[kMorisonLanes];
      for (int i = 0; i < count; ++i) {
        const auto& z = depths[(i + trial) % 5];
        MorisonElement& e = batch[i];
        e.x1 = Eigen::Vector3d(10 * u(rng), 2 * u(rng), z[0]);
        e.x2 = e.x1 + Eigen::Vector3d(7 + u(rng), 2 * u(rng), z[1] - z[0]);
        e.water1 = &water[2 * i];
        e.water2 = &water[2 * i + 1];
        e.v1 = (i + trial) % 3 == 0 ? e.water1->velocity : vector(0.5);
        e.v2 = (i + trial) % 6 == 0 ? e.water2->velocity : vector(0.5);
        e.coefficients = coefficients(1.1, 0.9, (i + trial) % 2 ? 0.007 : 0.0);
        if (i % 3 == 2) e.coefficients.diameter = 0.9;
        e.surface = 0.0;
        if (z[0] > 0 && z[1] > 0) ++dry;
      }
      for (bool tangent : {true, false}) {
        Vector12d F[kMorisonLanes];
        Matrix12d K[kMorisonLanes];
        elementMorisonResiduals(count, batch, velocityFactor, F, tangent ? K : nullptr);
        for (int i = 0; i < count; ++i) {
          const MorisonElement& e = batch[i];
          Matrix12d oneK;
          const Vector12d one =
              elementMorisonResidual(e.x1, e.x2, e.v1, e.v2, *e.water1, *e.water2, e.coefficients,
                                     e.surface, velocityFactor, tangent ? &oneK : nullptr);
          const std::string where = "count " + std::to_string(count) + " trial " +
                                    std::to_string(trial) + " lane " + std::to_string(i);
          EXPECT_LE((F[i] - one).cwiseAbs().maxCoeff(), 1e-13 * one.cwiseAbs().maxCoeff()) << where;
          if (tangent) {
            EXPECT_LE((K[i] - oneK).cwiseAbs().maxCoeff(), 1e-13 * oneK.cwiseAbs().maxCoeff())
                << where;
          }
        }
      }
      // The added mass from the same batch (lanes), against elementAddedMassBlocks (zero for the
      // dry elements, exactly).
      Vector12Lanes lanes;
      AddedMassBlocks added[kMorisonLanes];
      elementMorisonResiduals(count, batch, velocityFactor, lanes, nullptr, added);
      for (int i = 0; i < count; ++i) {
        const MorisonElement& e = batch[i];
        const AddedMassBlocks one = elementAddedMassBlocks(e.x1, e.x2, e.coefficients, e.surface);
        const double scale =
            std::max(one.node1.cwiseAbs().maxCoeff(), one.node2.cwiseAbs().maxCoeff());
        EXPECT_LE((added[i].node1 - one.node1).cwiseAbs().maxCoeff(), 1e-13 * scale) << i;
        EXPECT_LE((added[i].node2 - one.node2).cwiseAbs().maxCoeff(), 1e-13 * scale) << i;
      }
    }
  EXPECT_GT(dry, 10);  // dry elements share batches with wet ones
}

// ---- the water surface ----

TEST(Morison, LoadIsContinuousAsEitherNodeCrossesTheSurface) {
  AiryWave wave;
  wave.t = 0.4;
  wave.current = CurrentProfile::uniform(0.6, 1.0);
  const Field field = [&](const Eigen::Vector3d& x) { return wave.at(x); };
  const MorisonCoefficients c = coefficients(1.0, 1.0, 0.005);
  const Eigen::Vector3d v(0.2, -0.1, 0.3);
  const Eigen::Vector3d deep(0, 0, -3), high(8, 2, 2), nearSurface(8, 2, 0);
  const double eps = 1e-7;
  const Eigen::Vector3d up(0, 0, eps);
  // The dry node gets wet: the element goes from partly to fully submerged.
  const Vector12d below = loadAt(deep, nearSurface - up, v, v, field, c);
  const Vector12d above = loadAt(deep, nearSurface + up, v, v, field, c);
  EXPECT_GT(below.norm(), 100.0);
  EXPECT_LT((below - above).norm(), 1e-4 * below.norm());
  // The far half has weight ~1/2 of a sizable q_dry: a scheme that jumped there would fail this.
  EXPECT_GT(below.segment<3>(6).norm(), 0.2 * below.segment<3>(0).norm());
  // The last wet node dries: everything goes to zero.
  const Vector12d last = loadAt(nearSurface - up, high, v, v, field, c);
  const Vector12d dry = loadAt(nearSurface + up, high, v, v, field, c);
  EXPECT_EQ(dry.norm(), 0.0);
  EXPECT_LT(last.norm(), 1e-3);
}

TEST(Morison, PartlyWetElementInUniformWaterGetsTheWetLengthsLoad) {
  const MorisonCoefficients c = coefficients();
  const Eigen::Vector3d x1(0, 0, -3), x2(4, 0, 1), zero = Eigen::Vector3d::Zero();  // 3/4 wet
  const WaterKinematics w = still(Eigen::Vector3d(0, 1.2, 0));
  const Vector12d F = elementMorison(x1, x2, zero, zero, w, w, c, 0.0, nullptr, nullptr);
  const Eigen::Vector3d e1 = (x2 - x1).normalized();
  const Eigen::Vector3d q = morisonLoadPerLength(e1, w.velocity, zero, c);
  const double wetLength = 0.75 * (x2 - x1).norm();
  EXPECT_LT((sumOfForces(F) - wetLength * q).norm(), 1e-12 * wetLength * q.norm());
  // Only a dry element: nothing.
  const Vector12d none = elementMorison(x1 + Eigen::Vector3d(0, 0, 3.5), x2 + Eigen::Vector3d(0, 0, 3.5),
                                        zero, zero, w, w, c, 0.0, nullptr, nullptr);
  EXPECT_EQ(none.norm(), 0.0);
}

// ---- added mass ----

TEST(Morison, AddedMassActsOnlyNormalToTheAxisWithTraceTwoRhoCaAL) {
  const MorisonCoefficients c = coefficients(1.0, 1.3);
  const Eigen::Vector3d x1(1, 2, -30), x2 = x1 + Eigen::Vector3d(3, -4, 2.5);
  const double L = (x2 - x1).norm();
  const Eigen::Vector3d e1 = (x2 - x1) / L;
  const Matrix12d M = elementAddedMass(x1, x2, c, 0.0);
  Vector12d axial = Vector12d::Zero();
  axial.segment<3>(0) = e1;
  axial.segment<3>(6) = e1;
  const double m = kRho * c.addedMass * c.area() * L;
  EXPECT_LT((M * axial).norm(), 1e-12 * m);
  EXPECT_NEAR(M.trace(), 2 * m, 1e-12 * m);
  EXPECT_LT((M - M.transpose()).norm(), 1e-12 * m);
  // Rotational rows and columns and the node-to-node coupling are zero.
  for (int b : {1, 3}) {
    EXPECT_EQ(M.middleRows<3>(3 * b).norm(), 0.0);
    EXPECT_EQ(M.middleCols<3>(3 * b).norm(), 0.0);
  }
  EXPECT_EQ((M.block<3, 3>(0, 6).norm()), 0.0);
  // A normal acceleration of node 1 gets rho C_a A L/2 of it.
  const Eigen::Vector3d n = e1.cross(Eigen::Vector3d::UnitZ()).normalized();
  Vector12d a = Vector12d::Zero();
  a.segment<3>(0) = n;
  EXPECT_LT(((M * a).segment<3>(0) - 0.5 * m * n).norm(), 1e-12 * m);
  // Out of the water: none.
  EXPECT_EQ(elementAddedMass(x1 + Eigen::Vector3d(0, 0, 40), x2 + Eigen::Vector3d(0, 0, 40), c, 0.0)
                .norm(),
            0.0);
}

// ---- current profile ----

TEST(CurrentProfile, UniformEmptyAndInterpolated) {
  EXPECT_EQ(CurrentProfile().velocityAtDepth(10).norm(), 0.0);
  const CurrentProfile uniform = CurrentProfile::uniform(0.8, kPi / 2);
  for (double d : {0.0, 5.0, 500.0})
    EXPECT_LT((uniform.velocityAtDepth(d) - Eigen::Vector3d(0, 0.8, 0)).norm(), 1e-15);
  EXPECT_EQ(uniform.velocityGradientAt(-5, 0).norm(), 0.0);

  const CurrentProfile p({{0, 1.0, 0.0}, {10, 0.5, kPi / 2}, {50, 0.1, kPi / 2}});
  EXPECT_LT((p.velocityAtDepth(0) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
  const double s = 0.75, th = kPi / 4;  // halfway between the first two points
  EXPECT_LT((p.velocityAtDepth(5) - Eigen::Vector3d(s * std::cos(th), s * std::sin(th), 0)).norm(),
            1e-15);
  EXPECT_LT((p.velocityAtDepth(30) - Eigen::Vector3d(0, 0.3, 0)).norm(), 1e-15);
  EXPECT_LT((p.velocityAtDepth(80) - Eigen::Vector3d(0, 0.1, 0)).norm(), 1e-15);  // beyond: last
  // Depth measured from the surface: z = surface - depth.
  EXPECT_LT((p.velocityAt(-25, 5) - p.velocityAtDepth(30)).norm(), 1e-15);
  // Its z-gradient against central differences, inside two segments.
  for (double z : {-3.0, -22.0}) {
    const double h = 1e-6;
    const Eigen::Vector3d fd = (p.velocityAt(z + h, 0) - p.velocityAt(z - h, 0)) / (2 * h);
    const Eigen::Matrix3d G = p.velocityGradientAt(z, 0);
    EXPECT_LT((G.col(2) - fd).norm(), 1e-8) << z;
    EXPECT_EQ(G.leftCols<2>().norm(), 0.0);
  }
  EXPECT_THROW(CurrentProfile({{0, 1, 0}, {0, 1, 0}}), std::invalid_argument);
  EXPECT_THROW(CurrentProfile({{-1, 1, 0}}), std::invalid_argument);
}

}  // namespace
}  // namespace pipelay
