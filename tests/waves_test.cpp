// Waves (formulation.md §5, physics/waves/wave_field.h): Airy kinematics against the textbook
// expressions in deep and finite depth, the dispersion relation, the velocity field's divergence and
// curl and its analytic gradients against finite differences, the surface treatment (stretching,
// air), a sea as the sum of its components, the spectra's moments, the discretised seas' variance
// and reproducibility, the fast sine, cosine and exponential against glibc, and the random
// generator against its published reference outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "waves/exponential.h"
#include "waves/quad.h"
#include "waves/sine_cosine.h"
#include "waves/splitmix64.h"
#include "vessel/vessel_motion.h"
#include "waves/wave_field.h"

namespace pipelay {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;

WaterColumn deepWater() { return WaterColumn{kG, std::numeric_limits<double>::infinity(), 0.0}; }
WaterColumn finiteWater(double depth, double surface = 0.0) {
  return WaterColumn{kG, depth, surface};
}

// A short-crested test sea: components in several directions, finite depth.
WaveField mixedSea(const WaterColumn& water) {
  std::vector<WaveComponent> c;
  c.push_back(makeComponent(1.2, 0.55, 0.3, 0.1, water));
  c.push_back(makeComponent(0.7, 0.81, 2.0, 1.7, water));
  c.push_back(makeComponent(0.4, 1.13, -1.1, 4.0, water));
  c.push_back(makeComponent(0.2, 0.33, 3.5, 5.5, water));
  return WaveField(water, c);
}

// sineCosine and exponential compiled as the wave field's loops are (waves/quad.h): the clone this
// processor runs (AVX2 with FMA on most), next to the tests' own baseline x86-64 calls.
PIPELAY_SEA_KERNEL void dispatchedSineCosine(const double* theta, int n, double* c, double* s) {
  sineCosine(theta, n, c, s);
}
PIPELAY_SEA_KERNEL void dispatchedExponential(const double* x, int n, double* e) {
  exponential(x, n, e);
}

TEST(Waves, SplitMix64MatchesItsReferenceOutputs) {
  // The reference sequence for seed 1234567 (Vigna's splitmix64.c; the Rosetta Code task
  // "Pseudo-random numbers/Splitmix64" lists the same five numbers).
  SplitMix64 random(1234567);
  EXPECT_EQ(random.next(), 6457827717110365317ULL);
  EXPECT_EQ(random.next(), 3203168211198807973ULL);
  EXPECT_EQ(random.next(), 9817491932198370423ULL);
  EXPECT_EQ(random.next(), 4593380528125082431ULL);
  EXPECT_EQ(random.next(), 16408922859458223821ULL);
  // uniform() is the top 53 bits of next(): the same stream, in [0, 1).
  SplitMix64 a(42), b(42);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.uniform();
    EXPECT_EQ(u, static_cast<double>(b.next() >> 11) / 9007199254740992.0);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

// The wave field's own sine and cosine against glibc's (correctly rounded here): within 4e-16 of
// them over every quadrant, near the multiples of pi/2 where the reduction cancels most, and up to
// the fast path's limit; beyond it glibc's values themselves. Both builds: baseline and dispatched.
TEST(Waves, FastSineCosineMatchesTheLibraryTo4e16) {
  for (auto* sineCosine : {&pipelay::sineCosine, &dispatchedSineCosine}) {
    std::vector<double> theta;
    SplitMix64 random(7);
    for (int i = 0; i < 20000; ++i) theta.push_back((2 * random.uniform() - 1) * 1e4);
    for (int i = 0; i < 2000; ++i) theta.push_back((2 * random.uniform() - 1) * kFastPhaseLimit);
    for (int k = -1000; k <= 1000; ++k)
      for (double off : {0.0, 1e-12, -1e-9, 3e-7}) theta.push_back(k * kPi / 2 + off);
    std::vector<double> c(theta.size()), s(theta.size());
    sineCosine(theta.data(), static_cast<int>(theta.size()), c.data(), s.data());
    double worst = 0;
    for (size_t i = 0; i < theta.size(); ++i) {
      worst = std::max(worst, std::abs(c[i] - std::cos(theta[i])));
      worst = std::max(worst, std::abs(s[i] - std::sin(theta[i])));
    }
    EXPECT_LT(worst, 4e-16);
    // One phase beyond the limit sends the whole array to glibc.
    const double big[5] = {0.3, 2 * kFastPhaseLimit, -1e9, -2.0, 1.0};
    double cb[5], sb[5];
    sineCosine(big, 5, cb, sb);
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(cb[i], std::cos(big[i]));
      EXPECT_EQ(sb[i], std::sin(big[i]));
    }
    const double nan[3] = {0.5, std::numeric_limits<double>::quiet_NaN(), 1.5};
    sineCosine(nan, 3, cb, sb);
    EXPECT_TRUE(std::isnan(cb[1]) && std::isnan(sb[1]));
    EXPECT_EQ(cb[2], std::cos(1.5));
  }
}

// The depth profiles' exponential against glibc's (correctly rounded): within 1 ulp over the fast
// path's range, where the profiles' k z of short waves at depth and the decaying e^{-k(z+2d)} of
// finite depth lie, and glibc's own values beyond it (subnormal and zero results, overflow). Both
// builds: baseline and dispatched.
TEST(Waves, FastExponentialMatchesTheLibraryTo1Ulp) {
  for (auto* exponential : {&pipelay::exponential, &dispatchedExponential}) {
    std::vector<double> x;
    SplitMix64 random(11);
    for (int i = 0; i < 20000; ++i) x.push_back(-kFastExpLimit * random.uniform());
    for (int i = 0; i < 20000; ++i) x.push_back(-60 * random.uniform());
    for (int i = 0; i < 2000; ++i) x.push_back(kFastExpLimit * random.uniform());
    for (int k = -1021; k <= 1021; ++k)  // near the reduction's boundaries (n + 1/2) ln 2
      for (double off : {0.0, 1e-12, -1e-9}) x.push_back((k + 0.5) * std::log(2.0) + off);
    for (double v : {0.0, -0.0, -1e-300, -kFastExpLimit, kFastExpLimit}) x.push_back(v);
    std::vector<double> e(x.size());
    exponential(x.data(), static_cast<int>(x.size()), e.data());
    std::int64_t worst = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      const std::int64_t ulps = static_cast<std::int64_t>(bitsOf(e[i]) - bitsOf(std::exp(x[i])));
      worst = std::max(worst, std::abs(ulps));
    }
    EXPECT_LE(worst, 1);
    EXPECT_EQ(e[x.size() - 5], 1.0);
    const double beyond[6] = {-1.0, -709.0, -745.0, -800.0,
                              -std::numeric_limits<double>::infinity(), 710.0};
    double eb[6];
    exponential(beyond, 6, eb);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(eb[i], std::exp(beyond[i])) << beyond[i];
    const double nan[2] = {-1.0, std::numeric_limits<double>::quiet_NaN()};
    exponential(nan, 2, eb);
    EXPECT_TRUE(std::isnan(eb[1]));
  }
}

TEST(Waves, FiniteDepthDispersionIsSolvedTo1e12) {
  for (double depth : {0.5, 3.0, 20.0, 100.0, 1000.0, 1e5}) {
    for (double omega : {0.01, 0.1, 0.3, 0.6, 1.0, 2.0, 5.0, 20.0}) {
      const double k = waveNumber(omega, kG, depth);
      EXPECT_NEAR(kG * k * std::tanh(k * depth) / (omega * omega), 1.0, 1e-12)
          << "depth " << depth << " omega " << omega;
    }
  }
  // Limits: deep water k = w^2/g; shallow water k -> w / sqrt(g d).
  EXPECT_DOUBLE_EQ(waveNumber(0.7, kG, std::numeric_limits<double>::infinity()), 0.49 / kG);
  EXPECT_NEAR(waveNumber(0.7, kG, 5000.0), 0.49 / kG, 1e-15);
  EXPECT_NEAR(waveNumber(0.001, kG, 2.0) / (0.001 / std::sqrt(kG * 2.0)), 1.0, 1e-6);
  EXPECT_THROW(waveNumber(-1.0, kG, 10.0), std::invalid_argument);
  EXPECT_THROW(waveNumber(1.0, kG, 0.0), std::invalid_argument);
}

TEST(Waves, DeepWaterRegularWaveMatchesAiry) {
  const double H = 4.0, T = 10.0, mu = kPi / 6, eps = 0.3;
  const WaveField field = WaveField::regular(deepWater(), H, T, mu, eps);
  const double w = 2 * kPi / T, k = w * w / kG, a = H / 2;
  ASSERT_EQ(field.components().size(), 1u);
  EXPECT_DOUBLE_EQ(field.components()[0].waveNumber, k);
  const Eigen::Vector3d d(std::cos(mu), std::sin(mu), 0);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(12.0, -7.0, -5.0), Eigen::Vector3d(-40, 3, -60),
                                   Eigen::Vector3d(0, 0, -0.2)}) {
    for (double t : {0.0, 3.7, 11.2}) {
      const double theta = w * t - k * (p.x() * d.x() + p.y() * d.y()) + eps;
      EXPECT_NEAR(field.elevation(p.x(), p.y(), t), a * std::cos(theta), 1e-13);
      const double e = std::exp(k * p.z());
      const WaveKinematics kin = field.kinematics(p, t);
      const Eigen::Vector3d u(a * w * e * std::cos(theta) * d.x(), a * w * e * std::cos(theta) * d.y(),
                              -a * w * e * std::sin(theta));
      const Eigen::Vector3d acc(-a * w * w * e * std::sin(theta) * d.x(),
                                -a * w * w * e * std::sin(theta) * d.y(),
                                -a * w * w * e * std::cos(theta));
      EXPECT_LT((kin.velocity - u).norm(), 1e-13);
      EXPECT_LT((kin.acceleration - acc).norm(), 1e-13);
      EXPECT_LT((field.velocity(p, t) - u).norm(), 1e-13);
      EXPECT_LT((field.acceleration(p, t) - acc).norm(), 1e-13);
    }
  }
  // Under a crest (theta = 0) the water moves forward, in the direction of travel.
  const Eigen::Vector3d crest = Eigen::Vector3d(eps / k * d.x(), eps / k * d.y(), -1.0);
  EXPECT_GT(field.velocity(crest, 0.0).dot(d), 0.0);
  EXPECT_NEAR(field.elevation(crest.x(), crest.y(), 0.0), a, 1e-12);
}

TEST(Waves, FiniteDepthRegularWaveMatchesAiry) {
  const double depth = 30.0, H = 3.0, T = 12.0, mu = -2.2, eps = 1.1, surface = 5.0;
  const WaterColumn water = finiteWater(depth, surface);
  const WaveField field = WaveField::regular(water, H, T, mu, eps);
  const double w = 2 * kPi / T, a = H / 2;
  const double k = field.components()[0].waveNumber;
  EXPECT_NEAR(w * w, kG * k * std::tanh(k * depth), 1e-12 * w * w);
  const Eigen::Vector3d d(std::cos(mu), std::sin(mu), 0);
  for (double zLocal : {-0.5, -10.0, -29.0, -30.0}) {
    for (double t : {0.4, 7.9}) {
      const Eigen::Vector3d p(8.0, 21.0, surface + zLocal);
      const double theta = w * t - k * (p.x() * d.x() + p.y() * d.y()) + eps;
      // The textbook form: u = a g k / w cosh(k(z+d))/cosh(kd) cos(theta), etc.
      const double ch = std::cosh(k * (zLocal + depth)) / std::cosh(k * depth);
      const double sh = std::sinh(k * (zLocal + depth)) / std::cosh(k * depth);
      const double uh = a * kG * k / w * ch * std::cos(theta);
      const double uz = -a * kG * k / w * sh * std::sin(theta);
      const double ah = -a * kG * k * ch * std::sin(theta);
      const double az = -a * kG * k * sh * std::cos(theta);
      const WaveKinematics kin = field.kinematics(p, t);
      EXPECT_LT((kin.velocity - Eigen::Vector3d(uh * d.x(), uh * d.y(), uz)).norm(), 1e-12);
      EXPECT_LT((kin.acceleration - Eigen::Vector3d(ah * d.x(), ah * d.y(), az)).norm(), 1e-12);
      EXPECT_NEAR(field.surfaceHeight(p.x(), p.y(), t), surface + a * std::cos(theta), 1e-12);
    }
  }
  // No flow through the seabed.
  EXPECT_NEAR(field.velocity(Eigen::Vector3d(3, 4, surface - depth), 2.0).z(), 0.0, 1e-15);
}

// The field groups components by direction and pads each group to an even length (wave_field.h):
// with directions repeated out of order and groups of odd length it is still the sum of its
// components, each a field of its own, in deep and finite depth, from near the surface to the seabed.
TEST(Waves, GroupedComponentsSumToTheSeparateFields) {
  for (const WaterColumn& water : {deepWater(), finiteWater(35.0, 1.5)}) {
    std::vector<WaveComponent> c;
    const double directions[7] = {0.8, -2.1, 0.8, 3.0, -2.1, 0.8, 1.9};
    for (int i = 0; i < 7; ++i)
      c.push_back(makeComponent(0.2 + 0.1 * i, 0.4 + 0.15 * i, directions[i], 0.9 * i, water));
    const WaveField sea(water, c);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(7, -3, water.surfaceLevel - 4),
                                     Eigen::Vector3d(-25, 40, water.surfaceLevel - 33),
                                     Eigen::Vector3d(2, 1, water.surfaceLevel - 0.01)}) {
      double t = 13.7;  // then on to a crest over p
      while (sea.elevation(p.x(), p.y(), t) < 0.2) t += 0.05;
      WaveKinematics sum;
      SurfacePoint surface;
      surface.height = water.surfaceLevel;
      for (const WaveComponent& one : c) {
        const WaveField alone(water, {one});
        const SurfacePoint s = alone.surface(p.x(), p.y(), t);
        surface.height += s.height - water.surfaceLevel;
        surface.slope += s.slope;
        const WaveKinematics k = alone.kinematics(p, t, true);
        sum.velocity += k.velocity;
        sum.acceleration += k.acceleration;
        sum.velocityGradient += k.velocityGradient;
        sum.accelerationGradient += k.accelerationGradient;
      }
      const SurfacePoint s = sea.surface(p.x(), p.y(), t);
      EXPECT_NEAR(s.height, surface.height, 1e-14);
      EXPECT_LT((s.slope - surface.slope).norm(), 1e-15);
      ASSERT_LT(p.z(), s.height);
      const WaveKinematics k = sea.kinematics(p, t, true);
      EXPECT_LT((k.velocity - sum.velocity).norm(), 1e-14);
      EXPECT_LT((k.acceleration - sum.acceleration).norm(), 1e-14);
      EXPECT_LT((k.velocityGradient - sum.velocityGradient).norm(), 1e-14);
      EXPECT_LT((k.accelerationGradient - sum.accelerationGradient).norm(), 1e-14);
    }
  }
}

// A sea of many components against its sums written out one component at a time with glibc's
// cos, sin and exp: the field's vectorised loops (four components at a time, runs padded with
// zero amplitudes, AVX2 and FMA where the processor has them) agree to round-off, 1e-13 (the
// phases' own rounding, ~1e-16 w t, dominates: fused or not, w t - k xbar rounds differently).
// Three directions whose runs (11, 6, 5 components) all need padding, deep and finite depth.
TEST(Waves, VectorisedSumsMatchTheDirectSums) {
  for (const WaterColumn& water : {deepWater(), finiteWater(45.0, 1.0)}) {
    std::vector<WaveComponent> c;
    SplitMix64 random(3);
    const double directions[3] = {0.4, -1.9, 2.8};
    for (int i = 0; i < 22; ++i) {
      const double direction = directions[i < 11 ? 0 : i < 17 ? 1 : 2];
      c.push_back(makeComponent(0.05 + 0.1 * random.uniform(), 0.3 + 2 * random.uniform(),
                                direction, 2 * kPi * random.uniform(), water));
    }
    const WaveField sea(water, c);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(12, -7, -3.5), Eigen::Vector3d(-80, 30, -20),
                                     Eigen::Vector3d(3, 140, -40)}) {
      for (double t : {0.0, 9.3, 123.4}) {
        SurfacePoint surface;
        surface.height = water.surfaceLevel;
        WaveKinematics sum;
        const double z = p.z() - water.surfaceLevel;
        for (const WaveComponent& one : c) {
          const double a = one.amplitude, w = one.frequency, k = one.waveNumber;
          const Eigen::Vector3d d(std::cos(one.direction), std::sin(one.direction), 0);
          const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
          const double theta = w * t - k * (p.x() * d.x() + p.y() * d.y()) + one.phase;
          const double h = water.depth;
          const double C = water.deep() ? std::exp(k * z) : std::cosh(k * (z + h)) / std::sinh(k * h);
          const double S = water.deep() ? C : std::sinh(k * (z + h)) / std::sinh(k * h);
          surface.height += a * std::cos(theta);
          surface.slope += a * k * std::sin(theta) * d.head<2>();
          sum.velocity += a * w * (C * std::cos(theta) * d - S * std::sin(theta) * up);
          sum.acceleration -= a * w * w * (C * std::sin(theta) * d + S * std::cos(theta) * up);
          // The gradients as wave_field.cpp writes them: P d d^T + Q (z d^T + d z^T) - P z z^T.
          const auto gradient = [&](double P, double Q) -> Eigen::Matrix3d {
            return P * d * d.transpose() + Q * (up * d.transpose() + d * up.transpose()) -
                   P * up * up.transpose();
          };
          sum.velocityGradient +=
              gradient(a * w * k * C * std::sin(theta), a * w * k * S * std::cos(theta));
          sum.accelerationGradient +=
              gradient(a * w * w * k * C * std::cos(theta), -a * w * w * k * S * std::sin(theta));
        }
        const SurfacePoint s = sea.surface(p.x(), p.y(), t);
        EXPECT_NEAR(s.height, surface.height, 1e-13);
        EXPECT_LT((s.slope - surface.slope).norm(), 1e-13);
        ASSERT_LT(p.z(), s.height);
        const WaveKinematics k = sea.kinematics(p, t, true);
        EXPECT_LT((k.velocity - sum.velocity).norm(), 1e-13);
        EXPECT_LT((k.acceleration - sum.acceleration).norm(), 1e-13);
        EXPECT_LT((k.velocityGradient - sum.velocityGradient).norm(), 1e-13);
        EXPECT_LT((k.accelerationGradient - sum.accelerationGradient).norm(), 1e-13);
        SurfacePoint below;
        const WaveKinematics kb = sea.kinematicsBelowSurface(p, t, below);
        EXPECT_EQ(below.height, s.height);
        EXPECT_EQ(kb.velocity, k.velocity);
        EXPECT_EQ(kb.accelerationGradient, k.accelerationGradient);
      }
    }
  }
}

TEST(Waves, KinematicSurfaceConditionHolds) {
  // Linear theory: w(z = 0) = d(eta)/dt, in deep and finite depth.
  for (const WaterColumn& water : {deepWater(), finiteWater(25.0)}) {
    const WaveField field = mixedSea(water);
    const double x = 13, y = -4, t = 6.3, h = 1e-5;
    const double detadt = (field.elevation(x, y, t + h) - field.elevation(x, y, t - h)) / (2 * h);
    EXPECT_NEAR(field.velocity(Eigen::Vector3d(x, y, 0.0), t).z(), detadt, 1e-8);
  }
}

TEST(Waves, VelocityIsDivergenceFreeAndIrrotationalAndGradientsAreExact) {
  for (const WaterColumn& water : {deepWater(), finiteWater(40.0)}) {
    const WaveField field = mixedSea(water);
    const double h = 1e-5;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(5, 7, -3), Eigen::Vector3d(-30, 12, -25)}) {
      const double t = 4.2;
      Eigen::Matrix3d du, da;  // finite differences, column j: d/dx_j
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(j);
        du.col(j) = (field.velocity(p + e, t) - field.velocity(p - e, t)) / (2 * h);
        da.col(j) = (field.acceleration(p + e, t) - field.acceleration(p - e, t)) / (2 * h);
      }
      const double scale = du.norm();
      ASSERT_GT(scale, 1e-3);
      EXPECT_LT(std::abs(du.trace()), 1e-8 * std::max(1.0, scale)) << "divergence";
      EXPECT_LT((du - du.transpose()).norm(), 1e-8 * std::max(1.0, scale)) << "curl";
      const WaveKinematics kin = field.kinematics(p, t, true);
      EXPECT_LT((kin.velocityGradient - du).norm(), 1e-8);
      EXPECT_LT((kin.accelerationGradient - da).norm(), 1e-8);
      // Exact, not only to the differences' accuracy.
      EXPECT_NEAR(kin.velocityGradient.trace(), 0.0, 1e-14);
      EXPECT_LT((kin.velocityGradient - kin.velocityGradient.transpose()).norm(), 1e-14);
      // The local acceleration is the time derivative of the velocity.
      const Eigen::Vector3d dudt = (field.velocity(p, t + h) - field.velocity(p, t - h)) / (2 * h);
      EXPECT_LT((kin.acceleration - dudt).norm(), 1e-8);
    }
  }
}

TEST(Waves, ConstantStretchingAboveStillWaterAndNothingInAir) {
  const WaterColumn water = finiteWater(50.0, 2.0);
  const WaveField field = WaveField::regular(water, 6.0, 9.0, 0.4);
  const double x = 3, y = 1;
  // Find a time with the crest near (x, y): eta close to +3 m.
  double t = 0;
  while (field.elevation(x, y, t) < 2.5) t += 0.05;
  const double eta = field.elevation(x, y, t);
  const WaveKinematics atStill = field.kinematics(Eigen::Vector3d(x, y, 2.0), t, true);
  const WaveKinematics inCrest = field.kinematics(Eigen::Vector3d(x, y, 2.0 + 0.5 * eta), t, true);
  EXPECT_EQ(inCrest.velocity, atStill.velocity);
  EXPECT_EQ(inCrest.acceleration, atStill.acceleration);
  // No change with z up there: the z column of the gradients is zero, the rest as at z = 0.
  EXPECT_EQ(inCrest.velocityGradient.col(2), Eigen::Vector3d::Zero());
  EXPECT_EQ(inCrest.velocityGradient.leftCols<2>(), atStill.velocityGradient.leftCols<2>());
  const WaveKinematics air = field.kinematics(Eigen::Vector3d(x, y, 2.0 + eta + 0.01), t, true);
  EXPECT_EQ(air.velocity, Eigen::Vector3d::Zero());
  EXPECT_EQ(air.acceleration, Eigen::Vector3d::Zero());
  EXPECT_EQ(air.velocityGradient, Eigen::Matrix3d::Zero());
  // Below the seabed: the seabed's values.
  EXPECT_EQ(field.velocity(Eigen::Vector3d(x, y, 2.0 - 55.0), t),
            field.velocity(Eigen::Vector3d(x, y, 2.0 - 50.0), t));
  // Still water: nothing anywhere.
  EXPECT_EQ(WaveField().velocity(Eigen::Vector3d(0, 0, -1), 1.0), Eigen::Vector3d::Zero());
  EXPECT_EQ(WaveField().elevation(0, 0, 1.0), 0.0);
}

// Spectral moment m_n = sum a_i^2/2 w_i^n of a discretised sea.
double discreteMoment(const std::vector<WaveComponent>& c, int n) {
  double m = 0;
  for (const WaveComponent& w : c) m += 0.5 * w.amplitude * w.amplitude * std::pow(w.frequency, n);
  return m;
}

TEST(Waves, PiersonMoskowitzHasTheVarianceAndZeroCrossingPeriodItIsGiven) {
  const double hs = 3.0, tz = 8.0;
  const WaveSpectrum pm = WaveSpectrum::piersonMoskowitz(hs, tz);
  // S = A w^-5 exp(-B w^-4): over [lo, hi] m0 = A/(4B) [e^{-B/hi^4} - e^{-B/lo^4}] and
  // m2 = (A/4) sqrt(pi/B) [erf(sqrt(B)/lo^2) - erf(sqrt(B)/hi^2)], exactly.
  const double A = 4 * std::pow(kPi, 3) * hs * hs / std::pow(tz, 4);
  const double B = 16 * std::pow(kPi, 3) / std::pow(tz, 4);
  const auto m0 = [&](double lo, double hi) {
    return A / (4 * B) * (std::exp(-B / std::pow(hi, 4)) - std::exp(-B / std::pow(lo, 4)));
  };
  const auto m2 = [&](double lo, double hi) {
    return A / 4 * std::sqrt(kPi / B) * (std::erf(std::sqrt(B) / (lo * lo)) - std::erf(std::sqrt(B) / (hi * hi)));
  };
  // Over (0, inf) the spectrum is exactly the sea it is named for.
  EXPECT_NEAR(m0(1e-9, 1e9) / (hs * hs / 16), 1.0, 1e-12);
  EXPECT_NEAR(2 * kPi * std::sqrt(m0(1e-9, 1e9) / m2(1e-9, 1e9)) / tz, 1.0, 1e-8);
  const double wp = pm.peakFrequency();
  EXPECT_NEAR(2 * kPi / wp / tz, 1.408, 1e-3);  // Tp = 1.408 Tz
  EXPECT_LT(pm.density(wp * 1.001), pm.density(wp));
  EXPECT_LT(pm.density(wp * 0.999), pm.density(wp));

  const double lo = 0.5 * wp, hi = 5 * wp;  // the default range
  for (bool random : {false, true}) {
    SpectrumDiscretisation options;
    options.components = 400;
    options.randomFrequencies = random;
    options.seed = 7;
    const std::vector<WaveComponent> c = discretiseSpectrum(pm, options, 0.0, deepWater());
    // The discrete sums against the truncated integrals (quadrature error only): band centres are
    // the midpoint rule, random frequencies a stratified sample of the same integral.
    EXPECT_NEAR(discreteMoment(c, 0) / m0(lo, hi), 1.0, random ? 3e-3 : 1e-4) << random;
    EXPECT_NEAR(discreteMoment(c, 2) / m2(lo, hi), 1.0, random ? 3e-3 : 1e-4) << random;
    // Against Hs and Tz themselves: the truncation keeps 99.8 % of m0 and 95 % of m2, so the
    // variance is within 0.5 % of Hs^2/16 and 2 pi sqrt(m0/m2) within 3 % of Tz (2.5 % long).
    EXPECT_NEAR(discreteMoment(c, 0) / (hs * hs / 16), 1.0, 5e-3);
    const double tzDiscrete = 2 * kPi * std::sqrt(discreteMoment(c, 0) / discreteMoment(c, 2));
    EXPECT_NEAR(tzDiscrete / tz, 1.025, 5e-3);
  }
}

TEST(Waves, LongRecordVarianceMatchesHsSquaredOver16) {
  // The time average of eta^2 over 3 hours at one point: the components' cross terms average out to
  // ~ a_i a_j / ((w_i - w_j) T), which with 150 random-frequency components is within 3 %.
  const double hs = 2.5;
  SpectrumDiscretisation options;
  options.components = 150;
  options.seed = 2024;
  for (const WaveSpectrum& s : {WaveSpectrum::piersonMoskowitz(hs, 7.0),
                                WaveSpectrum::jonswap(hs, 9.0, 3.3)}) {
    const WaveField field = WaveField::irregular(finiteWater(80.0), s, options, 0.7);
    double sum = 0, sum2 = 0;
    const int n = 21600;
    for (int i = 0; i < n; ++i) {
      const double eta = field.elevation(10.0, -20.0, 0.5 * i);
      sum += eta;
      sum2 += eta * eta;
    }
    const double variance = sum2 / n - (sum / n) * (sum / n);
    EXPECT_NEAR(variance / (hs * hs / 16), 1.0, 0.03);
    EXPECT_NEAR(discreteMoment(field.components(), 0) / (hs * hs / 16), 1.0, 0.01);
  }
}

TEST(Waves, JonswapIsNormalisedAndReducesToPiersonMoskowitz) {
  const double hs = 4.0, tp = 11.0;
  // gamma = 1: the Pierson-Moskowitz spectrum with the same peak, Tz = Tp (5 pi / 4)^{-1/4}.
  const WaveSpectrum j1 = WaveSpectrum::jonswap(hs, tp, 1.0);
  const WaveSpectrum pm = WaveSpectrum::piersonMoskowitz(hs, tp * std::pow(5 * kPi / 4, -0.25));
  EXPECT_NEAR(j1.normalisation(), 1.0, 1e-14);
  for (double w = 0.2; w < 3.0; w += 0.1) EXPECT_NEAR(j1.density(w), pm.density(w), 1e-12 * pm.density(pm.peakFrequency()));

  for (double gamma : {1.0, 2.0, 3.3, 7.0}) {
    const WaveSpectrum s = WaveSpectrum::jonswap(hs, tp, gamma);
    const double wp = 2 * kPi / tp;
    EXPECT_DOUBLE_EQ(s.peakFrequency(), wp);
    EXPECT_LT(s.density(wp * 1.001), s.density(wp));
    EXPECT_LT(s.density(wp * 0.999), s.density(wp));
    // Variance over (0, inf), numerically: Simpson over [0.3, 60.3] w_p in pieces of 0.1 w_p (w_p,
    // where sigma jumps, is a piece boundary), plus the tail beyond (Pierson-Moskowitz's, closed
    // form, ~1e-7 of the whole).
    double m0 = 0;
    for (int p = 0; p < 600; ++p) {
      const double a = wp * (0.3 + 0.1 * p), b = wp * (0.3 + 0.1 * (p + 1));
      const int n = 40;
      double sum = s.density(a) + s.density(b);
      for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * s.density(a + (b - a) * i / n);
      m0 += sum * (b - a) / n / 3;
    }
    m0 += s.normalisation() * hs * hs / 16 * (1 - std::exp(-1.25 / std::pow(60.3, 4)));
    EXPECT_NEAR(m0 / (hs * hs / 16), 1.0, 1e-6) << gamma;
    // DNV-RP-C205's approximation of the same normalisation, 1 - 0.287 ln(gamma), within 2 %.
    EXPECT_NEAR(s.normalisation() / (1 - 0.287 * std::log(gamma)), 1.0, 0.02) << gamma;
    // The discrete sea's variance over the default range [0.5, 5] w_p: band centres (the midpoint
    // rule) within 0.3 %; random frequencies, a stratified sample of a peak only a few bands wide,
    // within 1.5 %.
    for (bool random : {false, true}) {
      SpectrumDiscretisation options;
      options.components = 300;
      options.randomFrequencies = random;
      const std::vector<WaveComponent> c = discretiseSpectrum(s, options, 0.0, deepWater());
      EXPECT_NEAR(discreteMoment(c, 0) / (hs * hs / 16), 1.0, random ? 0.015 : 3e-3)
          << gamma << " " << random;
    }
  }
}

TEST(Waves, SeededSeasAreReproducibleAndSeedsDiffer) {
  const WaveSpectrum s = WaveSpectrum::jonswap(3.0, 10.0);
  SpectrumDiscretisation options;
  options.components = 50;
  options.seed = 99;
  const std::vector<WaveComponent> a = discretiseSpectrum(s, options, 0.5, deepWater());
  const std::vector<WaveComponent> b = discretiseSpectrum(s, options, 0.5, deepWater());
  ASSERT_EQ(a.size(), 50u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].amplitude, b[i].amplitude);
    EXPECT_EQ(a[i].frequency, b[i].frequency);
    EXPECT_EQ(a[i].waveNumber, b[i].waveNumber);
    EXPECT_EQ(a[i].phase, b[i].phase);
    EXPECT_EQ(a[i].direction, 0.5);
  }
  // The first phase is 2 pi times the generator's first uniform: the same sea on any machine.
  EXPECT_EQ(a[0].phase, 2 * kPi * SplitMix64(99).uniform());

  options.seed = 100;
  const std::vector<WaveComponent> c = discretiseSpectrum(s, options, 0.5, deepWater());
  int samePhases = 0;
  for (std::size_t i = 0; i < a.size(); ++i) samePhases += a[i].phase == c[i].phase;
  EXPECT_EQ(samePhases, 0);

  // Frequencies: each inside its band (random), or at the centre; the phases do not depend on the
  // choice.
  options.seed = 99;
  const double lo = 0.5 * s.peakFrequency(), dw = 4.5 * s.peakFrequency() / 50;
  options.randomFrequencies = false;
  const std::vector<WaveComponent> centred = discretiseSpectrum(s, options, 0.5, deepWater());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_GE(a[i].frequency, lo + i * dw - 1e-12);
    EXPECT_LE(a[i].frequency, lo + (i + 1) * dw + 1e-12);
    EXPECT_NEAR(centred[i].frequency, lo + (i + 0.5) * dw, 1e-12);
    EXPECT_EQ(centred[i].phase, a[i].phase);
    EXPECT_NEAR(a[i].amplitude, std::sqrt(2 * s.density(a[i].frequency) * dw), 1e-15);
  }
}

TEST(Waves, ComponentsRoundTripThroughPlainArrays) {
  const WaveField field = WaveField::irregular(finiteWater(60.0), WaveSpectrum::piersonMoskowitz(2, 6),
                                               SpectrumDiscretisation{}, 1.2);
  const std::vector<double> packed = packComponents(field.components());
  ASSERT_EQ(packed.size(), field.components().size() * kWaveComponentFields);
  const WaveField restored(field.water(), unpackComponents(packed));
  ASSERT_EQ(restored.components().size(), field.components().size());
  for (std::size_t i = 0; i < field.components().size(); ++i) {
    const WaveComponent &x = field.components()[i], &y = restored.components()[i];
    EXPECT_EQ(x.amplitude, y.amplitude);
    EXPECT_EQ(x.frequency, y.frequency);
    EXPECT_EQ(x.waveNumber, y.waveNumber);
    EXPECT_EQ(x.direction, y.direction);
    EXPECT_EQ(x.phase, y.phase);
  }
  const Eigen::Vector3d p(4, 5, -6);
  EXPECT_EQ(field.velocity(p, 33.0), restored.velocity(p, 33.0));
  EXPECT_THROW(unpackComponents(std::vector<double>(7, 1.0)), std::invalid_argument);
  const std::vector<WaveComponent> still{WaveComponent{1, 0, 0, 0, 0}};
  EXPECT_THROW(WaveField(deepWater(), still), std::invalid_argument);
  const std::vector<WaveComponent> lost{
      WaveComponent{1, 1, 0.1, std::numeric_limits<double>::quiet_NaN(), 0}};
  EXPECT_THROW(WaveField(deepWater(), lost), std::invalid_argument);
}

}  // namespace
}  // namespace pipelay

namespace pipelay {
namespace {

TEST(Waves, RampStartsTheSeaSmoothlyAndConsistently) {
  WaveField sea = WaveField::regular(WaterColumn{}, 2.0, 8.0, 0.3);
  const WaveField full = sea;
  sea.setRamp(10.0);
  const Eigen::Vector3d p(3, -2, -5);
  EXPECT_EQ(sea.elevation(1, 2, 0.0), 0.0);
  EXPECT_EQ(sea.kinematics(p, 0.0).velocity.norm(), 0.0);
  EXPECT_DOUBLE_EQ(sea.elevation(1, 2, 12.0), full.elevation(1, 2, 12.0));
  EXPECT_NEAR(sea.elevation(1, 2, 5.0), 0.5 * full.elevation(1, 2, 5.0), 1e-15);
  // During the ramp the acceleration is still the time derivative of the velocity.
  for (double t : {2.0, 5.0, 9.0}) {
    const double h = 1e-5;
    const Eigen::Vector3d fd = (sea.velocity(p, t + h) - sea.velocity(p, t - h)) / (2 * h);
    EXPECT_LT((fd - sea.acceleration(p, t)).norm(), 1e-7) << t;
  }
}

TEST(Vessel, RampedSeaRampsTheMotionWithConsistentRates) {
  WaveField sea = WaveField::regular(WaterColumn{}, 3.0, 9.0, 2.0);
  sea.setRamp(20.0);
  BoxHull hull;
  hull.length = 120;
  hull.beam = 25;
  hull.draught = 7;
  hull.kg = 8;
  const VesselMotion vessel({}, sea, boxRaoFunction(hull));
  EXPECT_LT(vessel.dofs(0.0).value.norm(), 1e-15);
  for (double t : {3.0, 10.0, 17.0}) {
    const double h = 1e-4;
    const VesselDofs q = vessel.dofs(t);
    const Vector6d rate = (vessel.dofs(t + h).value - vessel.dofs(t - h).value) / (2 * h);
    const Vector6d accel = (vessel.dofs(t + h).rate - vessel.dofs(t - h).rate) / (2 * h);
    EXPECT_LT((rate - q.rate).norm(), 1e-6) << t;
    EXPECT_LT((accel - q.acceleration).norm(), 1e-6) << t;
  }
}

}  // namespace
}  // namespace pipelay
