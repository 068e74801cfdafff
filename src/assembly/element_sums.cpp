#include "assembly/element_sums.h"

#include <stdexcept>

namespace pipelay {

void ElementSums::begin(const Model& model, const int* elements, int count) {
  if (count > kCapacity) throw std::logic_error("pipelay::ElementSums: chunk too large");
  count_ = count;
  cursor_ = 0;
  wantsTangent_ = assembler_.wantsTangent();
  for (int i = 0; i < count; ++i) {
    Slot& s = slots_[i];
    s.nodeA = model.elements[elements[i]].node[0];
    s.nodeB = model.elements[elements[i]].node[1];
    s.hasResidual = s.hasTangent = false;
  }
}

ElementSums::Slot* ElementSums::slotOf(int nodeA, int nodeB) {
  if (cursor_ < count_ && slots_[cursor_].nodeA == nodeA && slots_[cursor_].nodeB == nodeB)
    return &slots_[cursor_++];
  for (int i = 0; i < count_; ++i)
    if (slots_[i].nodeA == nodeA && slots_[i].nodeB == nodeB) {
      cursor_ = i + 1;
      return &slots_[i];
    }
  return nullptr;
}

// Flattened: g++ otherwise calls Eigen's loop over the 144 values out of line.
[[gnu::flatten]] void ElementSums::addPair(int nodeA, int nodeB, const Vector12d& residual,
                                           const Matrix12d* tangent) {
  Slot* s = slotOf(nodeA, nodeB);
  if (!s) return assembler_.addPair(nodeA, nodeB, residual, tangent);
  const double squared[2] = {residual.head<6>().squaredNorm(), residual.tail<6>().squaredNorm()};
  // The first contribution is copied in, so that no slot needs zeroing.
  if (s->hasResidual) {
    s->residual += residual;
    s->squaredNorm[0] += squared[0];
    s->squaredNorm[1] += squared[1];
  } else {
    s->residual = residual;
    s->squaredNorm[0] = squared[0];
    s->squaredNorm[1] = squared[1];
    s->hasResidual = true;
  }
  if (!tangent || !wantsTangent_) return;
  if (s->hasTangent) {
    s->tangent += *tangent;
  } else {
    s->tangent = *tangent;
    s->hasTangent = true;
  }
}

void ElementSums::addPairs(int count, const int* nodeA, const int* nodeB, const Lanes* residual,
                           const Lanes* tangent) {
  Slot* slot[Lanes::kCount];
  for (int l = 0; l < count; ++l) {
    slot[l] = slotOf(nodeA[l], nodeB[l]);
    // A pair of no element here (none of the modules adds such pairs): one at a time.
    if (!slot[l]) return ContributionSink::addPairs(count, nodeA, nodeB, residual, tangent);
  }
  Lanes squared[2] = {Lanes(0.0), Lanes(0.0)};  // of each node's rows, as addPair
  for (int k = 0; k < 12; ++k) squared[k / 6] += residual[k] * residual[k];
  double* to[Lanes::kCount];
  bool add[Lanes::kCount];
  for (int l = 0; l < count; ++l) {
    Slot& s = *slot[l];
    to[l] = s.residual.data();
    add[l] = s.hasResidual;
    for (int n = 0; n < 2; ++n)
      s.squaredNorm[n] = s.hasResidual ? s.squaredNorm[n] + squared[n][l] : squared[n][l];
    s.hasResidual = true;
  }
  transposeLanes(residual, 12, count, to, add);
  if (!tangent || !wantsTangent_) return;
  for (int l = 0; l < count; ++l) {
    Slot& s = *slot[l];
    to[l] = s.tangent.data();
    add[l] = s.hasTangent;
    s.hasTangent = true;
  }
  transposeLanes(tangent, 144, count, to, add);
}

void ElementSums::flush() {
  for (int i = 0; i < count_; ++i) {
    const Slot& s = slots_[i];
    if (s.hasResidual)
      assembler_.addPairSum(s.nodeA, s.nodeB, s.residual, s.hasTangent ? &s.tangent : nullptr,
                            s.squaredNorm);
  }
  count_ = 0;
}

}  // namespace pipelay
