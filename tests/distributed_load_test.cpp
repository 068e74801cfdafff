// Equivalent nodal loads of a uniform line load (formulation.md §2) against statics and against a
// central finite difference of their own residual.
#include <gtest/gtest.h>

#include <random>

#include "distributed_load.h"

namespace pipelay {
namespace {

// Collects one pair contribution.
struct PairSink : ContributionSink {
  Vector12d r = Vector12d::Zero();
  Matrix12d K = Matrix12d::Zero();
  bool tangent = true;
  void addPair(int, int, const Vector12d& residual, const Matrix12d* k) override {
    r += residual;
    if (k) K += *k;
  }
  void addNode(int, const Vector6d&, const Matrix6d*) override {}
  bool wantsTangent() const override { return tangent; }
  void addRoundOff(int, double) override {}
  void addNodeMass(int, const Eigen::Matrix3d&) override {}
};

struct OneElement {
  Model model;
  Configuration configuration;
  Environment environment;
  std::vector<int> elements{0};
  OneElement() {
    model.sections.resize(1);
    model.addStraightLine("pipe", 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 0, 0), {4.0});
    configuration = Configuration::reference(model);
  }
  EvaluationContext context() const {
    return {model, configuration, environment, elements, 1.0};
  }
};

TEST(UniformLineLoad, HorizontalElementGetsFixedEndLoads) {
  // A horizontal element under q = -w k: forces wL/2 down at each node, moments +-wL^2/12 about y.
  OneElement one;
  PairSink sink;
  const double w = 1000;
  addUniformLineLoad(one.context(), 0, Eigen::Vector3d(0, 0, -w), sink);
  const double L = 4;
  EXPECT_DOUBLE_EQ(sink.r[2], w * L / 2);  // residual = -F_ext
  EXPECT_DOUBLE_EQ(sink.r[8], w * L / 2);
  EXPECT_DOUBLE_EQ(sink.r[4], -w * L * L / 12);
  EXPECT_DOUBLE_EQ(sink.r[10], w * L * L / 12);
}

TEST(UniformLineLoad, TangentMatchesCentralDifference) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 10; ++trial) {
    OneElement one;
    one.configuration.position[1] = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3;
    const Eigen::Vector3d q(u(rng) * 100, u(rng) * 100, -1000);
    PairSink sink;
    addUniformLineLoad(one.context(), 0, q, sink);
    Matrix12d fd = Matrix12d::Zero();
    const double h = 1e-6;
    for (int j = 0; j < 12; ++j) {
      if (j % 6 >= 3) continue;  // the loads do not depend on the triads (columns stay zero)
      OneElement plus = one, minus = one;
      plus.configuration.position[j / 6][j % 6] += h;
      minus.configuration.position[j / 6][j % 6] -= h;
      PairSink sp, sm;
      sp.tangent = sm.tangent = false;
      addUniformLineLoad(plus.context(), 0, q, sp);
      addUniformLineLoad(minus.context(), 0, q, sm);
      fd.col(j) = (sp.r - sm.r) / (2 * h);
    }
    EXPECT_LT((fd - sink.K).norm(), 1e-6 * sink.K.norm()) << "trial " << trial;
  }
}

// Collects each pair by element, in the order they come.
struct PairsSink : PairSink {
  std::vector<std::pair<int, int>> nodes;
  std::vector<Vector12d> residuals;
  std::vector<Matrix12d> tangents;
  void addPair(int a, int b, const Vector12d& residual, const Matrix12d* k) override {
    nodes.emplace_back(a, b);
    residuals.push_back(residual);
    tangents.push_back(k ? *k : Matrix12d::Zero());
  }
};

TEST(UniformLineLoad, EightAtOnceMatchOneAtATime) {
  // Gravity and line loads go eight elements at a time: each element gets what it gets alone.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  Model model;
  model.sections.resize(1);
  model.addStraightLine("pipe", 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(11, 0, 0),
                        std::vector<double>(11, 1.0));
  Configuration configuration = Configuration::reference(model);
  for (Eigen::Vector3d& x : configuration.position) x += 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  const Environment environment;
  const std::vector<int> elements{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const EvaluationContext c{model, configuration, environment, elements, 1.0};
  std::vector<Eigen::Vector3d> q;
  for (int e = 0; e < 11; ++e) q.emplace_back(100 * u(rng), 100 * u(rng), -1000 * (1 + u(rng)));
  PairsSink batched, alone;
  addUniformLineLoads(c, elements.data(), 8, q.data(), batched);
  addUniformLineLoads(c, elements.data() + 8, 3, q.data() + 8, batched);
  for (int e = 0; e < 11; ++e) addUniformLineLoad(c, e, q[e], alone);
  ASSERT_EQ(batched.nodes, alone.nodes);
  for (int e = 0; e < 11; ++e) {
    EXPECT_EQ(batched.residuals[e], alone.residuals[e]) << e;
    EXPECT_EQ(batched.tangents[e], alone.tangents[e]) << e;
  }
}

}  // namespace
}  // namespace pipelay
