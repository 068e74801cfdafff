// Vessel motion from RAOs (formulation.md §5, physics/vessel/vessel_motion.h): a regular wave
// through a constant RAO against the closed-form hang-off motion (rotations included), the table's
// interpolation and heading periodicity, the CSV format, forward speed, the analytic velocities and
// accelerations against finite differences, and the box hull's closed-form RAOs in long waves.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "vessel/vessel_motion.h"

namespace pipelay {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

Rao6 sampleRao() {
  Rao6 r;
  const double amplitude[6] = {0.3, 0.2, 0.9, 0.02, 0.015, 0.01};
  const double phase[6] = {-1.2, 0.4, -0.3, 2.0, 1.1, -2.5};
  for (int j = 0; j < 6; ++j) r[j] = {amplitude[j], phase[j]};
  return r;
}

Eigen::Matrix3d rx(double a) {
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return m;
}
Eigen::Matrix3d ry(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return m;
}
Eigen::Matrix3d rz(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return m;
}

void expectRaoNear(const Rao6& a, const Rao6& b, double tol) {
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(a[j].amplitude, b[j].amplitude, tol) << j;
    EXPECT_NEAR(std::remainder(a[j].phase - b[j].phase, 2 * kPi), 0.0, tol) << j;
  }
}

TEST(Vessel, RegularWaveThroughConstantRaoGivesClosedFormHangOffMotion) {
  const double H = 3.0, T = 9.0, mu = 200 * kDeg, eps = 0.7;
  const WaveField waves = WaveField::regular(WaterColumn{}, H, T, mu, eps);
  VesselPlacement placement;
  placement.reference = Eigen::Vector3d(40.0, -15.0, 0.0);
  placement.heading = 30 * kDeg;
  const Rao6 rao = sampleRao();
  const VesselMotion vessel(placement, waves, RaoTable::constant(rao));
  const Eigen::Vector3d r(-55.0, 8.0, 12.0);  // a stern hang-off point, above the waterline
  const double w = 2 * kPi / T, k = w * w / 9.81, a = H / 2;
  const double xbar = placement.reference.x() * std::cos(mu) + placement.reference.y() * std::sin(mu);
  for (double t : {0.0, 2.3, 7.1, 15.0}) {
    double xi[6];
    for (int j = 0; j < 6; ++j) xi[j] = rao[j].amplitude * a * std::cos(w * t - k * xbar + eps + rao[j].phase);
    const Eigen::Matrix3d Rv = rz(placement.heading);
    const Eigen::Matrix3d R = rz(xi[5]) * ry(xi[4]) * rx(xi[3]);
    const Eigen::Vector3d expected = placement.reference + Rv * (Eigen::Vector3d(xi[0], xi[1], xi[2]) + R * r);
    const PointMotion m = vessel.pointMotion(r, t);
    EXPECT_LT((m.position - expected).norm(), 1e-12) << t;
    EXPECT_LT((m.rotation - Rv * R).norm(), 1e-14) << t;
    const VesselDofs q = vessel.dofs(t);
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(q.value[j], xi[j], 1e-14);
  }
  // Positive roll lowers starboard, positive pitch the bow, positive yaw turns the bow to port.
  const RotationJet roll = rotationJet(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT((roll.r * Eigen::Vector3d(0, -1, 0)).z(), 0.0);
  const RotationJet pitch = rotationJet(Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT((pitch.r * Eigen::Vector3d(1, 0, 0)).z(), 0.0);
  const RotationJet yaw = rotationJet(Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_GT((yaw.r * Eigen::Vector3d(1, 0, 0)).y(), 0.0);
}

TEST(Vessel, VelocityAndAccelerationMatchFiniteDifferencesOfPosition) {
  // An irregular, short-crested sea, the box's RAOs, forward speed, a large offset: every term.
  const WaterColumn water{9.81, 150.0, 0.0};
  std::vector<WaveComponent> c = discretiseSpectrum(WaveSpectrum::jonswap(4.0, 9.0), SpectrumDiscretisation{40, 0, 0, true, 5}, 0.8, water);
  for (const WaveComponent& extra : discretiseSpectrum(WaveSpectrum::piersonMoskowitz(2.0, 6.0), SpectrumDiscretisation{20, 0, 0, true, 6}, 2.6, water)) {
    c.push_back(extra);
  }
  const WaveField waves(water, c);
  BoxHull hull;
  hull.length = 150;
  hull.beam = 32;
  hull.draught = 8;
  hull.kg = 14;
  VesselPlacement placement;
  placement.reference = Eigen::Vector3d(10, 20, 0);
  placement.heading = -0.4;
  placement.speed = 0.5;
  const VesselMotion vessel(placement, waves, boxRaoFunction(hull));
  const Eigen::Vector3d r(-70, 6, 15);
  const double h = 1e-3;
  for (double t : {3.0, 47.5, 300.0}) {
    const PointMotion m = vessel.pointMotion(r, t);
    const PointMotion p = vessel.pointMotion(r, t + h), n = vessel.pointMotion(r, t - h);
    const Eigen::Vector3d v = (p.position - n.position) / (2 * h);
    const Eigen::Vector3d acc = (p.position - 2 * m.position + n.position) / (h * h);
    EXPECT_LT((m.velocity - v).norm(), 1e-6 * std::max(1.0, v.norm())) << t;
    EXPECT_LT((m.acceleration - acc).norm(), 1e-4 * std::max(1.0, acc.norm())) << t;
    EXPECT_LT((m.acceleration - (p.velocity - n.velocity) / (2 * h)).norm(), 1e-6) << t;
    // Angular velocity: ~omega = R' R^T; and its derivative.
    const Eigen::Matrix3d W = (p.rotation - n.rotation) / (2 * h) * m.rotation.transpose();
    const Eigen::Vector3d omega(W(2, 1), W(0, 2), W(1, 0));
    EXPECT_LT((m.angularVelocity - omega).norm(), 1e-8) << t;
    EXPECT_LT((m.angularAcceleration - (p.angularVelocity - n.angularVelocity) / (2 * h)).norm(), 1e-8) << t;
    // The motion is not trivial: the test means something.
    EXPECT_GT(m.angularVelocity.norm(), 1e-4);
    EXPECT_GT((m.velocity - placement.speed * Eigen::Vector3d(std::cos(-0.4), std::sin(-0.4), 0)).norm(), 0.05);
  }
}

// dofs() sums four components at a time (waves/quad.h: AVX2 and FMA where the processor has them,
// the component count padded with zero amplitudes); against the sums written out per component
// with glibc's cos and sin it agrees to round-off (the phases' own, ~1e-16 w_e t, dominates).
// 13 components in two directions, forward speed.
TEST(Vessel, VectorisedDofsMatchTheDirectSums) {
  const WaterColumn water{9.81, 80.0, 0.0};
  std::vector<WaveComponent> c;
  for (int i = 0; i < 13; ++i)
    c.push_back(makeComponent(0.1 + 0.05 * i, 0.35 + 0.12 * i, i % 3 ? 0.9 : -2.2, 0.7 * i, water));
  BoxHull hull;
  hull.length = 130;
  hull.beam = 28;
  hull.draught = 7;
  hull.kg = 11;
  hull.speed = 1.5;
  VesselPlacement placement;
  placement.reference = Eigen::Vector3d(-15, 40, 0);
  placement.heading = 0.3;
  placement.speed = hull.speed;
  const VesselMotion vessel(placement, WaveField(water, c), boxRaoFunction(hull));
  for (double t : {0.0, 17.25, 95.0}) {
    VesselDofs direct;
    for (const VesselMotion::ComponentResponse& r : vessel.responses()) {
      const double we = r.encounterFrequency;
      for (int j = 0; j < 6; ++j) {
        const double theta = we * t + r.phase0 + r.phase[j];
        direct.value[j] += r.amplitude[j] * std::cos(theta);
        direct.rate[j] -= r.amplitude[j] * we * std::sin(theta);
        direct.acceleration[j] -= r.amplitude[j] * we * we * std::cos(theta);
      }
    }
    const VesselDofs q = vessel.dofs(t);
    EXPECT_LT((q.value - direct.value).norm(), 1e-13) << t;
    EXPECT_LT((q.rate - direct.rate).norm(), 1e-13) << t;
    EXPECT_LT((q.acceleration - direct.acceleration).norm(), 1e-13) << t;
    EXPECT_GT(direct.value.norm(), 0.01);  // not trivially zero
  }
}

TEST(Vessel, ForwardSpeedMovesTheVesselAndShiftsTheEncounterFrequency) {
  const double T = 10.0, mu = 0.0;  // waves along +x
  const WaveField waves = WaveField::regular(WaterColumn{}, 2.0, T, mu, 0.0);
  VesselPlacement placement;
  placement.heading = kPi;  // heading into the waves: head seas
  placement.speed = 2.0;
  placement.reference = Eigen::Vector3d(5, 1, 0);
  // Still water: steady motion only.
  const VesselMotion calm(placement);
  const PointMotion m = calm.pointMotion(Eigen::Vector3d(3, 0, 0), 10.0);
  EXPECT_LT((m.position - Eigen::Vector3d(5 - 20 - 3, 1, 0)).norm(), 1e-12);
  EXPECT_LT((m.velocity - Eigen::Vector3d(-2, 0, 0)).norm(), 1e-15);
  EXPECT_EQ(m.acceleration, Eigen::Vector3d::Zero());
  // Heave 1 m/m at zero phase: the vessel rides the wave at its moving position, at the encounter
  // frequency w_e = w + k U in head seas.
  Rao6 heave;
  heave[kHeave] = {1.0, 0.0};
  const VesselMotion vessel(placement, waves, RaoTable::constant(heave));
  const double w = 2 * kPi / T, k = w * w / 9.81, we = w + k * 2.0;
  ASSERT_EQ(vessel.responses().size(), 1u);
  EXPECT_NEAR(vessel.responses()[0].encounterFrequency, we, 1e-14);
  for (double t : {0.0, 4.0, 13.0}) {
    const Eigen::Vector3d x = vessel.meanReference(t);
    EXPECT_NEAR(vessel.dofs(t).value[kHeave], waves.elevation(x.x(), x.y(), t), 1e-12);
    EXPECT_NEAR(vessel.dofs(t + 2 * kPi / we).value[kHeave], vessel.dofs(t).value[kHeave], 1e-12);
  }
}

TEST(Vessel, TableInterpolatesBetweenRowsAlongTheShorterArc) {
  Rao6 a, b, c, d;
  for (int j = 0; j < 6; ++j) {
    a[j] = {1.0 + j, 350 * kDeg};
    b[j] = {3.0 + j, 10 * kDeg};
    c[j] = {2.0, 90 * kDeg};
    d[j] = {4.0, 170 * kDeg};
  }
  // Frequencies 0.5, 1.0; headings 0, 90 deg. values[h * nf + f].
  const RaoTable table({1.0, 0.5}, {90 * kDeg, 0.0}, {d, c, b, a});  // unsorted on purpose
  ASSERT_EQ(table.frequencies(), (std::vector<double>{0.5, 1.0}));
  ASSERT_EQ(table.headings(), (std::vector<double>{0.0, 90 * kDeg}));
  // Heading 0: a at w = 0.5, b at w = 1.0. Half way: amplitude mean, phase 0 (not 180).
  const Rao6 mid = table.at(0.75, 0.0);
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(mid[j].amplitude, 2.0 + j, 1e-14);
    EXPECT_NEAR(mid[j].phase, 0.0, 1e-14);
  }
  const Rao6 quarter = table.at(0.625, 0.0);
  EXPECT_NEAR(quarter[0].amplitude, 1.5, 1e-14);
  EXPECT_NEAR(quarter[0].phase, -5 * kDeg, 1e-14);
  // Bilinear: heading 45 deg, w = 0.75 -> the mean of the four corners (phases: 0 and 130 deg -> 65).
  const Rao6 centre = table.at(0.75, 45 * kDeg);
  EXPECT_NEAR(centre[0].amplitude, 0.5 * (2.0 + 3.0), 1e-14);
  EXPECT_NEAR(centre[0].phase, 65 * kDeg, 1e-14);
  // Outside the frequency range: the nearest row.
  expectRaoNear(table.at(0.1, 0.0), a, 1e-15);
  expectRaoNear(table.at(5.0, 90 * kDeg), d, 1e-15);
}

TEST(Vessel, TableIsPeriodicInHeading) {
  Rao6 a, b, c;
  for (int j = 0; j < 6; ++j) {
    a[j] = {1.0, 0.1};
    b[j] = {2.0, 0.2};
    c[j] = {5.0, -0.4};
  }
  // Headings 30, 180, 330 deg at one frequency.
  const RaoTable table({0.8}, {30 * kDeg, 180 * kDeg, -30 * kDeg}, {a, b, c});
  // Between 330 and 30 (through 0): half way at 0, and the same for any turn of 360 deg.
  const Rao6 zero = table.at(0.8, 0.0);
  EXPECT_NEAR(zero[2].amplitude, 3.0, 1e-14);
  EXPECT_NEAR(zero[2].phase, -0.15, 1e-14);
  for (double turn : {-720.0, -360.0, 360.0, 1080.0}) {
    for (double beta : {0.0, 10.0, 100.0, 200.0, 345.0}) {
      expectRaoNear(table.at(0.8, (beta + turn) * kDeg), table.at(0.8, beta * kDeg), 1e-12);
    }
  }
  const Rao6 at345 = table.at(0.8, 345 * kDeg);  // a quarter of the way from 330 to 390
  EXPECT_NEAR(at345[0].amplitude, 5.0 + 0.25 * (1.0 - 5.0), 1e-12);
  expectRaoNear(table.at(0.8, 30 * kDeg), a, 1e-14);
}

TEST(Vessel, CsvRoundTrip) {
  const std::string csv =
      "# test RAOs\n"
      "\n"
      "period_s, heading_deg, surge_amp_m/m, surge_phase_deg, sway_amp_m/m, sway_phase_deg, "
      "heave_amp_m/m, heave_phase_deg, roll_amp_deg/m, roll_phase_deg, pitch_amp_deg/m, "
      "pitch_phase_deg, yaw_amp_deg/m, yaw_phase_deg\n"
      "10,180,0.5,-90,0,0,0.8,-20,0,0,1.2,70,0,0\n"
      "5,180,0.1,-90,0,0,0.2,-60,0,0,0.4,30,0,0\n"
      "10,360,0.5,90,0,0,0.8,-20,0,0,1.2,-110,0,0\n"
      "5,0,0.1,90,0,0,0.2,-60,0,0,0.4,-150,0,0\n";
  std::istringstream in(csv);
  const RaoTable table = RaoTable::parseCsv(in, "test.csv");
  ASSERT_EQ(table.frequencies().size(), 2u);
  ASSERT_EQ(table.headings().size(), 2u);
  EXPECT_NEAR(table.frequencies()[0], 2 * kPi / 10, 1e-15);
  EXPECT_EQ(table.headings()[0], 0.0);  // 360 deg is heading 0
  const Rao6 head10 = table.at(2 * kPi / 10, kPi);
  EXPECT_NEAR(head10[kHeave].amplitude, 0.8, 1e-15);
  EXPECT_NEAR(head10[kHeave].phase, -20 * kDeg, 1e-15);
  EXPECT_NEAR(head10[kPitch].amplitude, 1.2 * kDeg, 1e-15);  // deg/m -> rad/m
  EXPECT_NEAR(head10[kPitch].phase, 70 * kDeg, 1e-15);
  EXPECT_NEAR(table.at(2 * kPi / 5, 0.0)[kSurge].phase, 90 * kDeg, 1e-15);

  // Written and read back: the same table, bit for bit.
  std::stringstream out;
  table.writeCsv(out);
  const RaoTable back = RaoTable::parseCsv(out, "written");
  ASSERT_EQ(back.frequencies(), table.frequencies());
  ASSERT_EQ(back.headings(), table.headings());
  for (int h = 0; h < 2; ++h) {
    for (int f = 0; f < 2; ++f) {
      for (int j = 0; j < 6; ++j) {
        EXPECT_EQ(back.value(h, f)[j].amplitude, table.value(h, f)[j].amplitude);
        EXPECT_EQ(back.value(h, f)[j].phase, table.value(h, f)[j].phase);
      }
    }
  }
  // And through a file.
  const std::string path = ::testing::TempDir() + "/pipelay_rao_roundtrip.csv";
  {
    std::ofstream file(path);
    table.writeCsv(file);
  }
  EXPECT_EQ(RaoTable::readCsv(path).at(1.0, 1.0)[kPitch].amplitude, table.at(1.0, 1.0)[kPitch].amplitude);

  // Malformed input is refused with the line it is on.
  const std::string header =
      "period_s,heading_deg,surge_amp_m/m,surge_phase_deg,sway_amp_m/m,sway_phase_deg,"
      "heave_amp_m/m,heave_phase_deg,roll_amp_deg/m,roll_phase_deg,pitch_amp_deg/m,"
      "pitch_phase_deg,yaw_amp_deg/m,yaw_phase_deg\n";
  const auto parse = [](const std::string& text) {
    std::istringstream s(text);
    return RaoTable::parseCsv(s, "bad.csv");
  };
  EXPECT_THROW(parse(header + "10,0,1,0,0,0,1,0,0,0,1,0,0,0\n10,90,1,0,0,0,1,0,0,0,1,0\n"), std::runtime_error);
  EXPECT_THROW(parse(header + "10,0,1,0,0,0,1,0,0,0,1,0,0,zero\n"), std::runtime_error);
  EXPECT_THROW(parse(header + "10,0,1,0,0,0,1,0,0,0,1,0,0,0\n10,360,1,0,0,0,1,0,0,0,1,0,0,0\n"),
               std::runtime_error);  // the same cell twice
  EXPECT_THROW(parse(header + "10,0,1,0,0,0,1,0,0,0,1,0,0,0\n5,90,1,0,0,0,1,0,0,0,1,0,0,0\n"),
               std::runtime_error);  // an incomplete grid
  EXPECT_THROW(parse("period_s,heading_deg,heave_amp_m/m,heave_phase_deg\n10,0,1,0\n"), std::runtime_error);
  EXPECT_THROW(parse("period_s,heading_deg,roll_amp_m/m\n"), std::runtime_error);
  try {
    parse(header + "10,0,1,0,0,0,1,0,0,0,1,0,0,x\n");
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:2:"), std::string::npos) << e.what();
  }
}

TEST(Vessel, BoxHullFollowsTheSurfaceInLongWaves) {
  BoxHull hull;
  hull.length = 120;
  hull.beam = 30;
  hull.draught = 6;
  hull.kg = 10;
  const double w = 0.03, k = w * w / 9.81;  // a 68 km wave: kL = 0.011
  for (double beta : {20.0, 70.0, 135.0, 180.0, 250.0}) {
    const double b = beta * kDeg;
    const Rao6 r = boxRao(hull, w, b);
    // The motion a * A cos(theta + zeta) against the surface's: heave cos(theta), surge
    // cos(beta) sin(theta), sway sin(beta) sin(theta), pitch -k cos(beta) sin(theta), roll
    // k sin(beta) sin(theta), yaw -k sin cos (L^2 - B^2)/(L^2 + B^2) cos(theta).
    const auto signedCos = [](const RaoEntry& e) { return e.amplitude * std::cos(e.phase); };
    const auto signedSin = [](const RaoEntry& e) { return -e.amplitude * std::sin(e.phase); };
    EXPECT_NEAR(signedCos(r[kHeave]), 1.0, 1e-3) << beta;
    EXPECT_NEAR(signedSin(r[kSurge]), std::cos(b), 1e-3) << beta;
    EXPECT_NEAR(signedSin(r[kSway]), std::sin(b), 1e-3) << beta;
    EXPECT_NEAR(signedSin(r[kPitch]) / k, -std::cos(b), 2e-3) << beta;
    // (roll: the dynamic amplification 1/(1 - (w/w_roll)^2) is still 1.0024 here)
    EXPECT_NEAR(signedSin(r[kRoll]) / k, std::sin(b), 3e-3) << beta;
    const double L2 = 120.0 * 120.0, B2 = 30.0 * 30.0;
    EXPECT_NEAR(signedCos(r[kYaw]) / k, -std::sin(b) * std::cos(b) * (L2 - B2) / (L2 + B2), 2e-3) << beta;
  }
  // Symmetry: no roll, sway or yaw in head or following seas; no pitch or surge in beam seas.
  for (double w2 : {0.3, 0.6, 1.0}) {
    const Rao6 head = boxRao(hull, w2, kPi), beam = boxRao(hull, w2, kPi / 2);
    EXPECT_NEAR(head[kRoll].amplitude, 0.0, 1e-12);
    EXPECT_NEAR(head[kSway].amplitude, 0.0, 1e-12);
    EXPECT_NEAR(head[kYaw].amplitude, 0.0, 1e-12);
    EXPECT_NEAR(beam[kPitch].amplitude, 0.0, 1e-12);
    EXPECT_NEAR(beam[kSurge].amplitude, 0.0, 1e-12);
    // Short waves: the heave response dies out along the hull.
    EXPECT_LT(boxRao(hull, 1.5, kPi)[kHeave].amplitude, 0.1);
  }
  // Roll resonance at w_roll = sqrt(g GM) / (0.4 B) in beam seas: amplification ~ 1/(2 zeta).
  const double gm = 3.0 + 900.0 / 72.0 - 10.0, wRoll = std::sqrt(9.81 * gm) / 12.0;
  const double kRollRes = wRoll * wRoll / 9.81, s = kRollRes * 15.0;
  const double gB = 3 * (std::sin(s) - s * std::cos(s)) / (s * s * s);
  EXPECT_NEAR(boxRao(hull, wRoll, kPi / 2)[kRoll].amplitude, kRollRes * gB / (2 * 0.1), 1e-12);
  // ... lagging the slope (sin theta, phase -90 deg) by 90 deg more.
  EXPECT_NEAR(std::remainder(boxRao(hull, wRoll, kPi / 2)[kRoll].phase + kPi, 2 * kPi), 0.0, 1e-12);
  // Degenerate hulls are refused.
  BoxHull tender = hull;
  tender.kg = 20;
  EXPECT_THROW(boxRao(tender, 0.5, 0.0), std::invalid_argument);
  BoxHull fast = hull;
  fast.speed = 30;
  EXPECT_THROW(boxRao(fast, 0.5, 0.0), std::domain_error);
}

}  // namespace
}  // namespace pipelay
