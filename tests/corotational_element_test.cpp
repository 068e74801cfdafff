// The corotational element against finite differences of its own residual, rigid-body motion,
// the local stiffness (5), and the automatic-differentiation oracle
// (corotational_element_reference.h) that the fast analytic implementation must reproduce.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "beam/corotational_element.h"
#include "beam/corotational_element_reference.h"
#include "model/configuration.h"

namespace pipelay {
namespace {

const BeamStiffness kPipe{7.0e9, 3.0e7, 2.3e7};  // roughly the paper's Table 1 pipe

Eigen::Quaterniond randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized();
}

// Applies the 12-vector increment [du1 w1 du2 w2] (spins through the triad update).
ElementNodes perturbed(const ElementNodes& s, const Eigen::Matrix<double, 12, 1>& d) {
  ElementNodes p = s;
  p.x1 += d.segment<3>(0);
  p.q1 = rotationQuaternion(d.segment<3>(3)) * s.q1;
  p.x2 += d.segment<3>(6);
  p.q2 = rotationQuaternion(d.segment<3>(9)) * s.q2;
  return p;
}

// A deformed element at an arbitrary large rigid rotation: random frame, then moderate local
// bending, twist and stretch.
ElementNodes randomDeformedElement(std::mt19937& rng, double L0) {
  std::uniform_real_distribution<double> small(-0.3, 0.3);
  const Eigen::Quaterniond frame = randomRotation(rng);
  ElementNodes s;
  s.x1 = Eigen::Vector3d(small(rng), small(rng), small(rng)) * 10;
  const Eigen::Vector3d localChord(L0 * (1 + 0.01 * small(rng)), 0.05 * L0 * small(rng),
                                   0.05 * L0 * small(rng));
  s.x2 = s.x1 + frame * localChord;
  s.q1 = frame * rotationQuaternion(Eigen::Vector3d(small(rng), small(rng), small(rng)));
  s.q2 = frame * rotationQuaternion(Eigen::Vector3d(small(rng), small(rng), small(rng)));
  return s;
}

TEST(CorotationalElement, TangentMatchesCentralDifferenceAtLargeRotations) {
  std::mt19937 rng(42);
  const double L0 = 5.0;
  for (int trial = 0; trial < 20; ++trial) {
    const ElementNodes s = randomDeformedElement(rng, L0);
    const auto r = evaluateCorotationalElement(s, L0, kPipe, true);
    Eigen::Matrix<double, 12, 12> fd;
    const double h = 1e-6;
    for (int j = 0; j < 12; ++j) {
      Eigen::Matrix<double, 12, 1> d = Eigen::Matrix<double, 12, 1>::Zero();
      d[j] = h;
      const auto plus = evaluateCorotationalElement(perturbed(s, d), L0, kPipe, false);
      const auto minus = evaluateCorotationalElement(perturbed(s, -d), L0, kPipe, false);
      fd.col(j) = (plus.force - minus.force) / (2 * h);
    }
    const double error = (fd - r.tangent).norm() / r.tangent.norm();
    EXPECT_LT(error, 1e-6) << "trial " << trial;
  }
}

TEST(CorotationalElement, RigidMotionGivesNoForce) {
  std::mt19937 rng(7);
  const double L0 = 3.0;
  ElementNodes s;
  s.x1 = Eigen::Vector3d(1, 2, 3);
  s.x2 = s.x1 + Eigen::Vector3d(L0, 0, 0);
  s.q1 = s.q2 = Eigen::Quaterniond::Identity();
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Quaterniond R = randomRotation(rng);
    ElementNodes m;
    m.x1 = R * s.x1 + Eigen::Vector3d(5, -4, 2);
    m.x2 = R * s.x2 + Eigen::Vector3d(5, -4, 2);
    m.q1 = R * s.q1;
    m.q2 = R * s.q2;
    const auto r = evaluateCorotationalElement(m, L0, kPipe, false);
    EXPECT_LT(r.force.norm(), 1e-6 * kPipe.EA * 1e-9) << "trial " << trial;
  }
}

TEST(CorotationalElement, SmallDeformationGivesLocalStiffness) {
  // Axial stretch: N = EA dL / L0; end rotation about local y: moments 4EI/L0 and 2EI/L0.
  const double L0 = 2.0;
  ElementNodes s;
  s.x1 = Eigen::Vector3d::Zero();
  s.x2 = Eigen::Vector3d(L0 + 1e-6, 0, 0);
  s.q1 = rotationQuaternion(Eigen::Vector3d(0, 1e-6, 0));
  s.q2 = Eigen::Quaterniond::Identity();
  const auto r = evaluateCorotationalElement(s, L0, kPipe, false);
  EXPECT_NEAR(r.localForce[3], kPipe.EA * 1e-6 / L0, 1e-6 * kPipe.EA * 1e-6 / L0);
  // Node 1 turned by 1e-6 about y with the chord fixed along x: the local rotations are measured
  // from the chord frame, so theta1 = 1e-6 and theta2 = 0, giving My1 = 4EI/L0 theta1, My2 = 2EI/L0 theta1.
  EXPECT_NEAR(r.localDeformation[1], 1e-6, 1e-12);
  EXPECT_NEAR(r.localDeformation[5], 0.0, 1e-12);
  EXPECT_NEAR(r.localForce[1], 4 * kPipe.EI / L0 * 1e-6, 1e-9 * kPipe.EI);
  EXPECT_NEAR(r.localForce[5], 2 * kPipe.EI / L0 * 1e-6, 1e-9 * kPipe.EI);
}

// A random unit vector times a length drawn uniformly from [0, maxAngle].
Eigen::Vector3d randomRotationVector(std::mt19937& rng, double maxAngle) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> angle(0.0, maxAngle);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * angle(rng);
}

// States for the fast-vs-oracle comparison: an element frame at an arbitrary large rotation, end
// rotations up to maxEndRotation (0.5 rad) from it about random axes (bending and twist), the
// chord stretched or shortened by up to 2 % and tilted by up to 0.1 rad, at a random place; each
// quaternion's sign drawn at random, so that q1 . q2 < 0 (the mean rotation's sign flip) occurs
// about half the time.
ElementNodes randomLargeRotationState(std::mt19937& rng, double L0, double maxEndRotation = 0.5) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::bernoulli_distribution flip(0.5);
  const Eigen::Quaterniond frame = randomRotation(rng);
  ElementNodes s;
  s.x1 = 100.0 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
  const Eigen::Vector3d localChord =
      rotationMatrix(randomRotationVector(rng, 0.1)) * Eigen::Vector3d(L0 * (1 + 0.02 * unit(rng)), 0, 0);
  s.x2 = s.x1 + frame * localChord;
  s.q1 = frame * rotationQuaternion(randomRotationVector(rng, maxEndRotation));
  s.q2 = frame * rotationQuaternion(randomRotationVector(rng, maxEndRotation));
  if (flip(rng)) s.q1.coeffs() *= -1;
  if (flip(rng)) s.q2.coeffs() *= -1;
  return s;
}

double relativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / b.norm();
}

// Everything but the tangent: the same with or without it.
void expectSameResidual(const CorotationalResponse& fast, const CorotationalResponse& oracle,
                        int trial) {
  EXPECT_LT(relativeDifference(fast.force, oracle.force), 1e-10) << "trial " << trial;
  EXPECT_LT(relativeDifference(fast.localDeformation, oracle.localDeformation), 1e-10)
      << "trial " << trial;
  EXPECT_LT(relativeDifference(fast.localForce, oracle.localForce), 1e-10) << "trial " << trial;
  EXPECT_LT((fast.frame - oracle.frame).norm(), 1e-12) << "trial " << trial;
  EXPECT_NEAR(fast.length, oracle.length, 1e-14 * oracle.length) << "trial " << trial;
}

TEST(CorotationalElement, FastMatchesReferenceAtLargeRotations) {
  std::mt19937 rng(2024);
  const double L0 = 4.0;
  int flipped = 0, largest = 0;
  double worst = 0;
  const int trials = 200;
  for (int trial = 0; trial < trials; ++trial) {
    const ElementNodes s = randomLargeRotationState(rng, L0);
    if (s.q1.dot(s.q2) < 0) ++flipped;
    const auto fast = evaluateCorotationalElement(s, L0, kPipe, true);
    const auto oracle = evaluateCorotationalElementReference(s, L0, kPipe, true);
    expectSameResidual(fast, oracle, trial);
    const double error = relativeDifference(fast.tangent, oracle.tangent);
    worst = std::max(worst, error);
    EXPECT_LT(error, 1e-10) << "trial " << trial;
    const Vector7d& d = oracle.localDeformation;
    if (std::max({std::abs(d[1]), std::abs(d[2]), std::abs(d[5]), std::abs(d[6])}) > 0.3) ++largest;
  }
  // The sample covers what it claims: both quaternion sign cases and large local rotations.
  EXPECT_GT(flipped, trials / 4);
  EXPECT_LT(flipped, 3 * trials / 4);
  EXPECT_GT(largest, trials / 10);
  char worstText[32];
  std::snprintf(worstText, sizeof worstText, "%.3e", worst);
  RecordProperty("worst_relative_tangent_difference", worstText);
}

TEST(CorotationalElement, FastMatchesReferenceAtLargeRelativeNodeRotations) {
  // End rotations up to 1.3 rad: the two triads up to 2.6 rad apart, so the mean rotation's spin
  // map G = [(I + ~w)/2, (I - ~w)/2] has |w| = tan(theta/4) up to 0.8 and its second-order part
  // weighs in, with local rotations still short of the 90 degree limit.
  std::mt19937 rng(31);
  const double L0 = 3.0;
  double largestW = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const ElementNodes s = randomLargeRotationState(rng, L0, 1.3);
    const double halfRelative = std::acos(std::min(1.0, std::abs(s.q1.dot(s.q2))));
    largestW = std::max(largestW, std::tan(0.5 * halfRelative));
    const auto fast = evaluateCorotationalElement(s, L0, kPipe, true);
    const auto oracle = evaluateCorotationalElementReference(s, L0, kPipe, true);
    expectSameResidual(fast, oracle, trial);
    EXPECT_LT(relativeDifference(fast.tangent, oracle.tangent), 1e-10) << "trial " << trial;
  }
  EXPECT_GT(largestW, 0.5);
}

TEST(CorotationalElement, FastMatchesReferenceWithoutTangent) {
  std::mt19937 rng(99);
  const double L0 = 7.5;
  for (int trial = 0; trial < 100; ++trial) {
    const ElementNodes s = randomLargeRotationState(rng, L0);
    const auto fast = evaluateCorotationalElement(s, L0, kPipe, false);
    expectSameResidual(fast, evaluateCorotationalElementReference(s, L0, kPipe, false), trial);
    // Asking for the tangent does not change the residual.
    const auto withTangent = evaluateCorotationalElement(s, L0, kPipe, true);
    EXPECT_EQ(fast.force, withTangent.force) << "trial " << trial;
    EXPECT_EQ(fast.localForce, withTangent.localForce) << "trial " << trial;
    // The section alone is the same, bit for bit.
    const CorotationalSection section = evaluateCorotationalSection(s, L0, kPipe);
    EXPECT_EQ(section.localDeformation, fast.localDeformation) << "trial " << trial;
    EXPECT_EQ(section.localForce, fast.localForce) << "trial " << trial;
    EXPECT_EQ(section.frame, fast.frame) << "trial " << trial;
    EXPECT_EQ(section.length, fast.length) << "trial " << trial;
  }
}

TEST(CorotationalElement, FastMatchesReferenceForOtherSectionsAndAtRest) {
  // Stiffness ratios far from the steel pipe's (a soft umbilical, a torsionally stiff member),
  // and the undeformed element (zero force: the tangent is the material stiffness alone).
  const BeamStiffness sections[] = {{1.0e5, 2.0e3, 5.0e1}, {3.0e8, 1.0e6, 9.0e6}};
  std::mt19937 rng(5);
  for (const BeamStiffness& k : sections)
    for (int trial = 0; trial < 20; ++trial) {
      const ElementNodes s = randomLargeRotationState(rng, 2.0);
      const auto fast = evaluateCorotationalElement(s, 2.0, k, true);
      const auto oracle = evaluateCorotationalElementReference(s, 2.0, k, true);
      expectSameResidual(fast, oracle, trial);
      EXPECT_LT(relativeDifference(fast.tangent, oracle.tangent), 1e-10) << "trial " << trial;
    }
  ElementNodes rest;
  rest.x1 = Eigen::Vector3d(1, -2, 3);
  const Eigen::Quaterniond frame = randomRotation(rng);
  rest.x2 = rest.x1 + frame * Eigen::Vector3d(2.0, 0, 0);
  rest.q1 = frame;
  rest.q2 = Eigen::Quaterniond(-frame.coeffs());
  const auto fast = evaluateCorotationalElement(rest, 2.0, kPipe, true);
  const auto oracle = evaluateCorotationalElementReference(rest, 2.0, kPipe, true);
  EXPECT_LT(fast.force.norm(), 1e-6);
  EXPECT_LT(relativeDifference(fast.tangent, oracle.tangent), 1e-10);
}

// The eight-at-once paths (what the beam module uses) against one element at a time: the same
// operations on each lane, so the same values to round-off (the compiler may fuse a multiply and
// an add in one and not the other: 1e-13 is a few hundred ulps of the largest entry, far below the
// 1e-10 to which the fast element matches the oracle). Batches of every size 1 to 8 (the lanes
// past the count are padding), elements of different lengths and sections side by side, local
// rotations from zero to 0.5 rad (so that some lanes take the arcsine series and others libm's).
TEST(CorotationalElement, EightAtOnceMatchOneAtATime) {
  std::mt19937 rng(808);
  const BeamStiffness sections[] = {kPipe, {1.0e5, 2.0e3, 5.0e1}, {3.0e8, 1.0e6, 9.0e6}};
  for (int count = 1; count <= kElementLanes; ++count)
    for (int trial = 0; trial < 10; ++trial) {
      ElementNodes nodes[kElementLanes];
      double length[kElementLanes];
      BeamStiffness stiffness[kElementLanes];
      for (int i = 0; i < count; ++i) {
        length[i] = 1.0 + 9.0 * std::uniform_real_distribution<double>(0, 1)(rng);
        stiffness[i] = sections[(i + trial) % 3];
        nodes[i] = (trial + i) % 4 == 0 ? randomLargeRotationState(rng, length[i], 0.05)
                                         : randomLargeRotationState(rng, length[i]);
      }
      // The section alone, eight at a time (the beam module's results and checks).
      CorotationalSection sections[kElementLanes];
      evaluateCorotationalSections(count, nodes, length, stiffness, sections);
      for (int i = 0; i < count; ++i) {
        const CorotationalSection one = evaluateCorotationalSection(nodes[i], length[i], stiffness[i]);
        EXPECT_LT(relativeDifference(sections[i].localForce, one.localForce), 1e-13) << i;
        EXPECT_LT(relativeDifference(sections[i].localDeformation, one.localDeformation), 1e-13) << i;
        EXPECT_LT((sections[i].frame - one.frame).norm(), 1e-14) << i;
        EXPECT_NEAR(sections[i].length, one.length, 1e-15 * one.length) << i;
      }
      for (bool tangent : {true, false}) {
        CorotationalResponse batch[kElementLanes];
        evaluateCorotationalElements(count, nodes, length, stiffness, tangent, batch);
        for (int i = 0; i < count; ++i) {
          const auto one = evaluateCorotationalElement(nodes[i], length[i], stiffness[i], tangent);
          const std::string where =
              "count " + std::to_string(count) + " trial " + std::to_string(trial) + " lane " +
              std::to_string(i);
          EXPECT_LT(relativeDifference(batch[i].force, one.force), 1e-13) << where;
          EXPECT_LT(relativeDifference(batch[i].localForce, one.localForce), 1e-13) << where;
          EXPECT_LT(relativeDifference(batch[i].localDeformation, one.localDeformation), 1e-13)
              << where;
          EXPECT_LT((batch[i].frame - one.frame).norm(), 1e-14) << where;
          EXPECT_NEAR(batch[i].length, one.length, 1e-15 * one.length) << where;
          if (tangent) {
            EXPECT_LT(relativeDifference(batch[i].tangent, one.tangent), 1e-13) << where;
          }
        }
      }
    }
}

TEST(CorotationalElement, EightAtOnceTangentMatchesCentralDifference) {
  std::mt19937 rng(43);
  const double L0 = 5.0;
  ElementNodes nodes[kElementLanes];
  double length[kElementLanes];
  BeamStiffness stiffness[kElementLanes];
  for (int i = 0; i < kElementLanes; ++i) {
    nodes[i] = randomDeformedElement(rng, L0);
    length[i] = L0;
    stiffness[i] = kPipe;
  }
  CorotationalResponse r[kElementLanes], plus[kElementLanes], minus[kElementLanes];
  evaluateCorotationalElements(kElementLanes, nodes, length, stiffness, true, r);
  Eigen::Matrix<double, 12, 12> fd[kElementLanes];
  const double h = 1e-6;
  for (int j = 0; j < 12; ++j) {
    Eigen::Matrix<double, 12, 1> d = Eigen::Matrix<double, 12, 1>::Zero();
    d[j] = h;
    ElementNodes up[kElementLanes], down[kElementLanes];
    for (int i = 0; i < kElementLanes; ++i) {
      up[i] = perturbed(nodes[i], d);
      down[i] = perturbed(nodes[i], -d);
    }
    evaluateCorotationalElements(kElementLanes, up, length, stiffness, false, plus);
    evaluateCorotationalElements(kElementLanes, down, length, stiffness, false, minus);
    for (int i = 0; i < kElementLanes; ++i) fd[i].col(j) = (plus[i].force - minus[i].force) / (2 * h);
  }
  for (int i = 0; i < kElementLanes; ++i)
    EXPECT_LT((fd[i] - r[i].tangent).norm() / r[i].tangent.norm(), 1e-6) << "lane " << i;
}

TEST(CorotationalElement, UnusableStateThrowsLikeReference) {
  // The arcsine guard is what turns a diverging (non-finite) iterate into std::domain_error, which
  // StaticProblem reports as an unusable iterate: both implementations must keep doing so.
  ElementNodes s;
  s.x1 = Eigen::Vector3d::Zero();
  s.x2 = Eigen::Vector3d(std::nan(""), 0, 0);
  s.q1 = s.q2 = Eigen::Quaterniond::Identity();
  EXPECT_THROW(evaluateCorotationalElementReference(s, 3.0, kPipe, true), std::domain_error);
  EXPECT_THROW(evaluateCorotationalElement(s, 3.0, kPipe, true), std::domain_error);
  EXPECT_THROW(evaluateCorotationalElement(s, 3.0, kPipe, false), std::domain_error);
  // Eight at once: one unusable element among good ones throws too.
  std::mt19937 rng(3);
  ElementNodes batch[kElementLanes];
  const double length[kElementLanes] = {3, 3, 3, 3, 3, 3, 3, 3};
  const BeamStiffness stiffness[kElementLanes] = {kPipe, kPipe, kPipe, kPipe,
                                                  kPipe, kPipe, kPipe, kPipe};
  for (ElementNodes& n : batch) n = randomLargeRotationState(rng, 3.0);
  batch[5] = s;
  CorotationalResponse out[kElementLanes];
  EXPECT_THROW(evaluateCorotationalElements(kElementLanes, batch, length, stiffness, true, out),
               std::domain_error);
  EXPECT_THROW(evaluateCorotationalElements(6, batch, length, stiffness, false, out),
               std::domain_error);
  EXPECT_NO_THROW(evaluateCorotationalElements(5, batch, length, stiffness, false, out));
}

}  // namespace
}  // namespace pipelay
