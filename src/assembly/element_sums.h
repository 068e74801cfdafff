// The element-wise modules' contributions (PhysicsModule::elementWise: the beam, gravity, buoyancy,
// hydrodynamics), summed per element before they reach the Jacobian. StaticProblem runs those
// modules on a few elements at a time (a chunk) into these sums and then adds each element's sum
// once: one scatter into the Jacobian's rows per element instead of one per module. A scatter
// finds the element's blocks among its rows' blocks and adds 24 strided rows of six values; a sum
// here is 156 contiguous additions into a 1.25 kB slot that stays in the L1 cache. At 20 elements
// this took 3 % off a J-lay time step's instructions.
//
// Everything else a module adds (nodal contributions, round-off, added mass) goes straight to the
// assembler. Each element's sum is over the modules in their order and is added in element order,
// so a row's sums do not depend on how the elements were cut into chunks or split between threads.
#pragma once

#include <array>

#include "assembly/assembler.h"
#include "model/model.h"
#include "module.h"

namespace pipelay {

class ElementSums : public ContributionSink {
 public:
  static constexpr int kCapacity = 16;  // elements per chunk: 20 kB of sums

  explicit ElementSums(Assembler& assembler) : assembler_(assembler) {}
  // The elements the following modules run on (at most kCapacity), their sums empty.
  void begin(const Model& model, const int* elements, int count);
  // The next module's contributions: it adds its pairs in the chunk's element order.
  void nextModule() { cursor_ = 0; }
  // Every element's sum into the assembler, in element order.
  void flush();

  void addPair(int nodeA, int nodeB, const Vector12d& residual, const Matrix12d* tangent) override;
  // Straight from the lanes into the slots, without unpacking them first.
  void addPairs(int count, const int* nodeA, const int* nodeB, const Lanes* residual,
                const Lanes* tangent) override;
  void addNode(int node, const Vector6d& residual, const Matrix6d* tangent) override {
    assembler_.addNode(node, residual, tangent);
  }
  bool wantsTangent() const override { return wantsTangent_; }
  void addRoundOff(int node, double force) override { assembler_.addRoundOff(node, force); }
  void addNodeMass(int node, const Eigen::Matrix3d& mass) override {
    assembler_.addNodeMass(node, mass);
  }

 private:
  struct Slot {
    int nodeA = -1, nodeB = -1;
    bool hasResidual = false, hasTangent = false;
    double squaredNorm[2] = {0, 0};  // of each contribution's node rows, summed
    Vector12d residual;
    Matrix12d tangent;
  };
  // The slot of the element with these nodes: the cursor's when it matches (the usual case: one
  // pair per element, in order), else found by search; null for a pair of no element here.
  Slot* slotOf(int nodeA, int nodeB);

  Assembler& assembler_;
  std::array<Slot, kCapacity> slots_;
  int count_ = 0, cursor_ = 0;
  bool wantsTangent_ = false;  // the assembler's, at begin()
};

}  // namespace pipelay
