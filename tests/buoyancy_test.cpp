// Buoyancy (formulation.md §3) against Archimedes, against finite differences of itself, and
// across the water surface.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "buoyancy/buoyancy.h"
#include "buoyancy/buoyancy_reference.h"
#include "io/scene_reader.h"
#include "model/configuration.h"
#include "scene_run.h"

namespace pipelay {
namespace {

constexpr double kPi = 3.14159265358979323846;
const double kQb = 0.25 * kPi * 0.32385 * 0.32385 * 1025 * 9.81;  // Table 1 pipe, empty: N/m

// A wiggly 3D line of n nodes below the surface (depth ~ -50 m), with unequal spacing, and nodal
// axes turned up to ~0.4 rad away from the local tangent: any shape the solver may meet.
struct RandomLine {
  std::vector<Eigen::Vector3d> x, axis;
  explicit RandomLine(int n, unsigned seed, double depth = -50) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < n; ++i) {
      const double s = i * 10.0 + 4.0 * u(rng);
      x.emplace_back(s, 8 * std::sin(0.05 * s) + u(rng), depth + 20 * std::cos(0.03 * s) + u(rng));
    }
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d tangent = (x[std::min(i + 1, n - 1)] - x[std::max(i - 1, 0)]).normalized();
      axis.push_back(rotationMatrix(0.4 * Eigen::Vector3d(u(rng), u(rng), u(rng))) * tangent);
    }
  }
  // Summed buoyancy force (no moments) and the line's length.
  Eigen::Vector3d totalForce(const BuoyancyOptions& options, double* length) const {
    Eigen::Vector3d F = Eigen::Vector3d::Zero();
    *length = 0;
    const int n = static_cast<int>(x.size());
    for (int e = 0; e + 1 < n; ++e) {
      const Vector12d f = elementBuoyancy(x[e], x[e + 1], axis[e], axis[e + 1], kQb, 0.0, e == 0,
                                          e + 2 == n, options, nullptr);
      F += f.segment<3>(0) + f.segment<3>(6);
      *length += (x[e + 1] - x[e]).norm();
    }
    return F;
  }
};

TEST(Buoyancy, FullySubmergedLineOfAnyShapeGetsArchimedesForce) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const RandomLine line(12, seed);
    double L = 0;
    const Eigen::Vector3d F = line.totalForce({true, true, true}, &L);
    const double archimedes = kQb * L;
    EXPECT_NEAR(F.z(), archimedes, 1e-9 * archimedes) << "seed " << seed;
    EXPECT_NEAR(F.x(), 0.0, 1e-9 * archimedes) << "seed " << seed;
    EXPECT_NEAR(F.y(), 0.0, 1e-9 * archimedes) << "seed " << seed;
  }
}

TEST(Buoyancy, EffectiveTensionModelGivesArchimedesAsAVerticalLoadOnEveryElement) {
  BuoyancyOptions effective;
  effective.effectiveTension = true;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const RandomLine line(12, seed);
    for (size_t e = 0; e + 1 < line.x.size(); ++e) {
      const Vector12d f = elementBuoyancy(line.x[e], line.x[e + 1], line.axis[e], line.axis[e + 1],
                                          kQb, 0.0, e == 0, e + 2 == line.x.size(), effective, nullptr);
      const double archimedes = kQb * (line.x[e + 1] - line.x[e]).norm();
      const Eigen::Vector3d sum = f.segment<3>(0) + f.segment<3>(6);
      EXPECT_NEAR(sum.z(), archimedes, 1e-12 * archimedes);
      EXPECT_NEAR(sum.head<2>().norm(), 0.0, 1e-12 * archimedes);
    }
  }
}

TEST(Buoyancy, WithoutAreaMismatchForceTheSumIsWrong) {
  // The paper's point (its Tables 2-3): without F_b4 the end faces of elements meeting at unequal
  // angles do not cancel. At 2000 m the pressure makes this large.
  const RandomLine line(6, 3, -2000);
  double L = 0;
  const Eigen::Vector3d F = line.totalForce({true, false, true}, &L);
  EXPECT_GT((F - kQb * L * Eigen::Vector3d::UnitZ()).norm(), 0.05 * kQb * L);
}

// The force vector at a state, with spins applied to the axes.
Vector12d forceAt(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2, const Eigen::Vector3d& a1,
                  const Eigen::Vector3d& a2, const Eigen::Matrix<double, 12, 1>& d,
                  const BuoyancyOptions& o, bool ends) {
  return elementBuoyancy(x1 + d.segment<3>(0), x2 + d.segment<3>(6),
                         rotationMatrix(d.segment<3>(3)) * a1, rotationMatrix(d.segment<3>(9)) * a2,
                         kQb, 0.0, ends, ends, o, nullptr);
}

TEST(Buoyancy, TangentMatchesCentralDifferenceIncludingSurfaceCrossing) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  // Fully submerged, crossing the surface either way, and in air.
  const double depths[][2] = {{-30, -25}, {-3, 2}, {4, -1.5}, {3, 5}};
  for (const auto& z : depths)
    for (bool moments : {true, false})
      for (bool mismatch : {true, false})
      for (bool effective : {false, true}) {  // pressure, and the effective-tension model
        const BuoyancyOptions o{moments, mismatch, true, effective};
        const Eigen::Vector3d x1(u(rng), u(rng), z[0]), x2(8 + u(rng), 2 * u(rng), z[1]);
        const Eigen::Vector3d chord = (x2 - x1).normalized();
        const Eigen::Vector3d a1 = rotationMatrix(0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng))) * chord;
        const Eigen::Vector3d a2 = rotationMatrix(0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng))) * chord;
        Matrix12d K;
        elementBuoyancy(x1, x2, a1, a2, kQb, 0.0, true, true, o, &K);
        Matrix12d fd;
        const double h = 1e-6;
        for (int j = 0; j < 12; ++j) {
          Eigen::Matrix<double, 12, 1> d = Eigen::Matrix<double, 12, 1>::Zero();
          d[j] = h;
          fd.col(j) = (forceAt(x1, x2, a1, a2, d, o, true) - forceAt(x1, x2, a1, a2, -d, o, true)) / (2 * h);
        }
        const double scale = std::max(K.norm(), 1e-12);
        if (z[0] > 0 && z[1] > 0) {
          EXPECT_EQ(K.norm(), 0.0);  // in air: nothing at all
        }
        EXPECT_LT((fd - K).norm(), 1e-6 * scale + 1e-6) << "z " << z[0] << " " << z[1];
      }
}

TEST(Buoyancy, ForceWithoutTangentEqualsTheTangentEvaluationsForce) {
  // Without dF the force is evaluated on values alone: the same arithmetic, so the same numbers.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  const double depths[][2] = {{-30, -25}, {-3, 2}, {4, -1.5}, {3, 5}};
  for (const auto& z : depths)
    for (bool moments : {true, false})
      for (bool effective : {false, true}) {
        const BuoyancyOptions o{moments, true, true, effective};
        const Eigen::Vector3d x1(u(rng), u(rng), z[0]), x2(8 + u(rng), 2 * u(rng), z[1]);
        const Eigen::Vector3d chord = (x2 - x1).normalized();
        const Eigen::Vector3d a1 = rotationMatrix(0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng))) * chord;
        const Eigen::Vector3d a2 = rotationMatrix(0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng))) * chord;
        Matrix12d K;
        const Vector12d withTangent = elementBuoyancy(x1, x2, a1, a2, kQb, 0.0, true, true, o, &K, 7.5);
        const Vector12d alone = elementBuoyancy(x1, x2, a1, a2, kQb, 0.0, true, true, o, nullptr, 7.5);
        EXPECT_LE((alone - withTangent).cwiseAbs().maxCoeff(),
                  1e-15 * withTangent.cwiseAbs().maxCoeff())
            << "z " << z[0] << " " << z[1];
      }
}

TEST(Buoyancy, AnalyticTangentEqualsTheDualNumberOraclesAtRandomStates) {
  // The analytic force and tangent (buoyancy.cpp) against the dual-number implementation
  // (buoyancy_reference.cpp): the force to a few ulps, the tangent to round-off, for every option,
  // capped or open ends, with and without a rest length, under water, cut by the surface either
  // way (and with a node on it), in air. And the module's use of linearity: the force and tangent
  // of -q_b are exactly -F and -dF.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  const double depths[][2] = {{-30, -25}, {-3, 2}, {4, -1.5}, {3, 5}, {0.0, -2}};
  int trial = 0;
  for (const auto& z : depths)
    for (int options = 0; options < 16; ++options)
      for (int ends = 0; ends < 4; ++ends) {
        const BuoyancyOptions o{(options & 1) != 0, (options & 2) != 0, (options & 4) != 0,
                                (options & 8) != 0};
        const bool first = (ends & 1) != 0, last = (ends & 2) != 0;
        const double rest = trial % 3 == 0 ? 0.0 : 8.5;
        const std::string label = "trial " + std::to_string(trial++);
        const Eigen::Vector3d x1(u(rng), u(rng), z[0]), x2(8 + u(rng), 2 * u(rng), z[1]);
        const Eigen::Vector3d chord = (x2 - x1).normalized();
        const Eigen::Vector3d a1 = rotationMatrix(0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng))) * chord;
        const Eigen::Vector3d a2 = rotationMatrix(0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng))) * chord;
        Matrix12d K, ref, negative;
        const Vector12d F = elementBuoyancy(x1, x2, a1, a2, kQb, 0.0, first, last, o, &K, rest);
        // The same arithmetic, but the compiler may fuse multiply-adds (x86-64-v3) differently in
        // the three: equal to a few ulps of the largest component.
        const Vector12d Fref = elementBuoyancyReference(x1, x2, a1, a2, kQb, 0.0, first, last, o, &ref, rest);
        const Vector12d Fonly = elementBuoyancy(x1, x2, a1, a2, kQb, 0.0, first, last, o, nullptr, rest);
        const double scaleF = Fref.cwiseAbs().maxCoeff();
        EXPECT_LE((F - Fref).cwiseAbs().maxCoeff(), 1e-14 * scaleF) << label;
        EXPECT_LE((Fonly - Fref).cwiseAbs().maxCoeff(), 1e-14 * scaleF) << label;
        EXPECT_LE((K - ref).cwiseAbs().maxCoeff(), 1e-13 * ref.cwiseAbs().maxCoeff()) << label;
        EXPECT_EQ(elementBuoyancy(x1, x2, a1, a2, -kQb, 0.0, first, last, o, &negative, rest), -F)
            << label;
        EXPECT_EQ(negative, Matrix12d(-K)) << label;
      }
}

TEST(Buoyancy, EightAtOnceMatchOneAtATime) {
  // elementBuoyancies (what the buoyancy module calls) against elementBuoyancy for every batch
  // size 1 to 8 and every option: the same operations per lane (wet or dry nodes and capped ends
  // as factors 0 or 1), so the same values to round-off (1e-13 of the largest entry, as against
  // the oracle above). Side by side in a batch: elements under water, cut by the surface either
  // way, in air, capped at either end or not, two q_b and rest lengths.
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> u(-1, 1);
  const double depths[][2] = {{-30, -25}, {-3, 2}, {4, -1.5}, {3, 5}, {0.0, -2}};
  for (int options = 0; options < 16; ++options)
    for (int count = 1; count <= kBuoyancyLanes; ++count) {
      const BuoyancyOptions o{(options & 1) != 0, (options & 2) != 0, (options & 4) != 0,
                              (options & 8) != 0};
      BuoyancyElement batch[kBuoyancyLanes];
      for (int i = 0; i < count; ++i) {
        const auto& z = depths[(i + options) % 5];
        BuoyancyElement& e = batch[i];
        e.x1 = Eigen::Vector3d(u(rng), u(rng), z[0]);
        e.x2 = Eigen::Vector3d(8 + u(rng), 2 * u(rng), z[1]);
        const Eigen::Vector3d chord = (e.x2 - e.x1).normalized();
        e.axis1 = rotationMatrix(0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng))) * chord;
        e.axis2 = rotationMatrix(0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng))) * chord;
        e.qb = i % 2 ? kQb : -0.4 * kQb;
        e.surface = 0.0;
        e.firstIsEnd = (i + count) % 3 == 0;
        e.lastIsEnd = (i + count) % 4 == 1;
        e.restLength = i % 3 ? 8.5 : 7.9;
      }
      for (bool tangent : {true, false}) {
        Vector12d F[kBuoyancyLanes];
        Matrix12d K[kBuoyancyLanes];
        elementBuoyancies(count, batch, o, F, tangent ? K : nullptr);
        for (int i = 0; i < count; ++i) {
          const BuoyancyElement& e = batch[i];
          Matrix12d oneK;
          const Vector12d one =
              elementBuoyancy(e.x1, e.x2, e.axis1, e.axis2, e.qb, e.surface, e.firstIsEnd,
                              e.lastIsEnd, o, tangent ? &oneK : nullptr, e.restLength);
          const std::string where = "options " + std::to_string(options) + " count " +
                                    std::to_string(count) + " lane " + std::to_string(i);
          EXPECT_LE((F[i] - one).cwiseAbs().maxCoeff(), 1e-13 * one.cwiseAbs().maxCoeff()) << where;
          if (tangent) {
            EXPECT_LE((K[i] - oneK).cwiseAbs().maxCoeff(), 1e-13 * oneK.cwiseAbs().maxCoeff())
                << where;
          }
        }
      }
    }
}

TEST(Buoyancy, EffectiveTensionModelGetsArchimedesAcrossAJointOfTwoSections) {
  // A pipe (100 m, D = 0.32385 m) and a wire (50 m, D = 0.064 m) in one line inclined at 30
  // degrees, submerged and held at every node: the supports hold exactly Archimedes' force on the
  // displaced volume, vertical. (The pressure model leaves the step between the two areas out;
  // see buoyancy.h.)
  const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  char end[96];
  std::snprintf(end, sizeof end, "[%.17g, 0, %.17g]", 150 * c, -100 + 150 * s);
  const std::string text = R"(
sections:
  - {name: pipe, outer_diameter: 0.32385, wall_thickness: 0.0175, youngs_modulus: 207.0e9,
     poisson_ratio: 0.3, density: 7700}
  - {name: wire, outer_diameter: 0.064, wall_thickness: 0.0319, youngs_modulus: 1.0e11,
     poisson_ratio: 0.3, density: 7850, cable: true}
lines:
  - name: line
    start: [0, 0, -100]
    end: )" + std::string(end) + R"(
    segments:
      - {name: pipe, section: pipe, length: 100, elements: 10}
      - {name: wire, section: wire, length: 50, elements: 5}
modules: {beam: {}, buoyancy: {model: effective_tension}}
stages:
  - name: hold
    boundary_conditions:
      - {node: line.all, fix: all}
)";
  SceneRun run(parseScene(text, "joint.yaml"));
  const double archimedes = 1025 * 9.81 * 0.25 * kPi * (0.32385 * 0.32385 * 100 + 0.064 * 0.064 * 50);
  EXPECT_NEAR(run.figures.at("reaction line.all Fz"), -archimedes, 1e-9 * archimedes);
  EXPECT_NEAR(run.figures.at("reaction line.all Fx"), 0.0, 1e-9 * archimedes);
}

TEST(Buoyancy, ForcesAreContinuousAsANodeCrossesTheSurface) {
  const Eigen::Vector3d a = Eigen::Vector3d(1, 0, 0.5).normalized();
  const Eigen::Vector3d x1(0, 0, -5);
  auto force = [&](double z2) {
    return elementBuoyancy(x1, Eigen::Vector3d(10, 0, z2), a, a, kQb, 0.0, false, false,
                           {true, true, true}, nullptr);
  };
  // Node 2 just under, at, and just above the surface.
  const Vector12d under = force(-1e-9), at = force(0.0), above = force(1e-9);
  EXPECT_LT((under - at).norm(), 1e-6 * kQb);
  EXPECT_LT((above - at).norm(), 1e-6 * kQb);
  // And the whole pipe just below, at and just above the surface: from full buoyancy to none,
  // continuously through a half-wet element (node 1 wet, node 2 dry).
  auto flat = [&](double z) {
    return elementBuoyancy(Eigen::Vector3d(0, 0, z), Eigen::Vector3d(10, 0, z), Eigen::Vector3d::UnitX(),
                           Eigen::Vector3d::UnitX(), kQb, 0.0, false, false, {true, true, true}, nullptr);
  };
  EXPECT_NEAR(flat(-1e-9).segment<3>(0).z() + flat(-1e-9).segment<3>(6).z(), 10 * kQb, 1e-6 * kQb);
  EXPECT_LT(flat(1e-9).norm(), 1e-12);
}

}  // namespace
}  // namespace pipelay
