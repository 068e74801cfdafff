// ElementSums: contributions summed per element and added once give what adding each of them to
// the assembler gives (to round-off), the force scale included, one at a time or eight at once
// from lanes (addPairs); pairs out of order, skipped or of no element of the chunk still land in
// their rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "assembly/dof_map.h"
#include "assembly/element_sums.h"

namespace pipelay {
namespace {

struct Contribution {
  int element;
  Vector12d residual;
  Matrix12d tangent;
};

// Up to eight contributions of the model's elements added at once, packed into lanes.
void addPacked(ContributionSink& sink, const Model& model, const Contribution* c, int count) {
  Lanes residual[12], tangent[144];
  int a[Lanes::kCount], b[Lanes::kCount];
  for (int l = 0; l < count; ++l) {
    a[l] = model.elements[c[l].element].node[0];
    b[l] = model.elements[c[l].element].node[1];
    for (int k = 0; k < 12; ++k) residual[k].set(l, c[l].residual[k]);
    for (int k = 0; k < 144; ++k) tangent[k].set(l, c[l].tangent.data()[k]);
  }
  sink.addPairs(count, a, b, residual, tangent);
}

struct Outputs {
  std::vector<double> residual, jacobian, forceSquared;
};

// A straight line of `elements` elements, on one rank.
Model line(int elements) {
  Model model;
  model.sections.push_back(PipeSection{});
  model.addStraightLine("pipe", 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(elements, 0, 0),
                        std::vector<double>(elements, 1.0));
  return model;
}

Outputs outputs(const DofMap& map) {
  Outputs o;
  o.residual.assign(6 * map.graph.ownedCount(), 0.0);
  o.jacobian.assign(36 * map.graph.blockCount(), 0.0);
  return o;
}

void scale(const Assembler& assembler, const DofMap& map, Outputs& o) {
  for (int r = 0; r < map.graph.ownedCount(); ++r) o.forceSquared.push_back(assembler.forceSquared(r));
}

// Componentwise, relative to the largest magnitude of each vector.
void expectClose(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  double largest = 0;
  for (double v : a) largest = std::max(largest, std::abs(v));
  for (size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-14 * largest) << what << " " << i;
}

TEST(ElementSums, AddLikeTheAssemblerWhateverTheOrderOfThePairs) {
  const int elements = 37;  // three chunks, the last one short
  const Model model = line(elements);
  const DofMap map = DofMap::build(model, 0, 1);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  // Three "modules", each one random contribution per element; the second skips every fifth
  // element, the third adds its pairs in reverse order, and the first adds them eight at a time.
  std::vector<std::vector<Contribution>> modules(3);
  for (int m = 0; m < 3; ++m)
    for (int e = 0; e < elements; ++e) {
      if (m == 1 && e % 5 == 0) continue;
      Contribution c{e, Vector12d::NullaryExpr([&] { return u(rng); }),
                     Matrix12d::NullaryExpr([&] { return 1e3 * u(rng); })};
      modules[m].push_back(c);
    }
  std::reverse(modules[2].begin(), modules[2].end());

  Outputs direct = outputs(map), summed = outputs(map);
  Assembler one(map, 0, map.graph.ownedCount()), two(map, 0, map.graph.ownedCount());
  one.start(direct.residual.data(), direct.jacobian.data(), nullptr);
  for (const auto& module : modules)
    for (const Contribution& c : module)
      one.addPair(model.elements[c.element].node[0], model.elements[c.element].node[1], c.residual,
                  &c.tangent);
  one.finish();
  scale(one, map, direct);

  two.start(summed.residual.data(), summed.jacobian.data(), nullptr);
  ElementSums sums(two);
  std::vector<int> all(elements);
  for (int e = 0; e < elements; ++e) all[e] = e;
  for (int first = 0; first < elements; first += ElementSums::kCapacity) {
    const int count = std::min(ElementSums::kCapacity, elements - first);
    sums.begin(model, all.data() + first, count);
    for (size_t m = 0; m < modules.size(); ++m) {
      sums.nextModule();
      std::vector<Contribution> chunk;
      for (const Contribution& c : modules[m])
        if (c.element >= first && c.element < first + count) chunk.push_back(c);
      if (m == 0) {
        for (size_t i = 0; i < chunk.size(); i += Lanes::kCount)
          addPacked(sums, model, chunk.data() + i,
                    static_cast<int>(std::min<size_t>(Lanes::kCount, chunk.size() - i)));
        continue;
      }
      for (const Contribution& c : chunk)
        sums.addPair(model.elements[c.element].node[0], model.elements[c.element].node[1],
                     c.residual, &c.tangent);
    }
    sums.flush();
  }
  two.finish();
  scale(two, map, summed);

  expectClose(direct.residual, summed.residual, "residual");
  expectClose(direct.jacobian, summed.jacobian, "Jacobian");
  expectClose(direct.forceSquared, summed.forceSquared, "force scale");
}

TEST(ElementSums, PassAPairOfNoElementOfTheChunkStraightThrough) {
  const Model model = line(4);
  const DofMap map = DofMap::build(model, 0, 1);
  Outputs direct = outputs(map), summed = outputs(map);
  Assembler one(map, 0, map.graph.ownedCount()), two(map, 0, map.graph.ownedCount());
  const Vector12d r = Vector12d::LinSpaced(1, 12);
  const Matrix12d K = Matrix12d::Constant(2.0);
  one.start(direct.residual.data(), direct.jacobian.data(), nullptr);
  one.addPair(3, 4, r, &K);  // element 3
  one.finish();
  two.start(summed.residual.data(), summed.jacobian.data(), nullptr);
  ElementSums sums(two);
  const int chunk[] = {0, 1};
  sums.begin(model, chunk, 2);
  sums.nextModule();
  sums.addPair(3, 4, r, &K);
  sums.flush();
  two.finish();
  EXPECT_EQ(direct.residual, summed.residual);
  EXPECT_EQ(direct.jacobian, summed.jacobian);
  EXPECT_EQ(one.forceSquared(3), two.forceSquared(3));
  // From lanes, beside a pair of the chunk: the same.
  Outputs packed = outputs(map);
  Assembler three(map, 0, map.graph.ownedCount());
  three.start(packed.residual.data(), packed.jacobian.data(), nullptr);
  ElementSums lanes(three);
  lanes.begin(model, chunk, 2);
  lanes.nextModule();
  const Contribution pairs[2] = {{0, r, K}, {3, r, K}};  // element 0 (of the chunk), element 3
  addPacked(lanes, model, pairs, 2);
  lanes.flush();
  three.finish();
  Outputs expected = outputs(map);
  Assembler four(map, 0, map.graph.ownedCount());
  four.start(expected.residual.data(), expected.jacobian.data(), nullptr);
  four.addPair(0, 1, r, &K);
  four.addPair(3, 4, r, &K);
  four.finish();
  EXPECT_EQ(expected.residual, packed.residual);
  EXPECT_EQ(expected.jacobian, packed.jacobian);
}

}  // namespace
}  // namespace pipelay
