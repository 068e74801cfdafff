// Equivalent nodal forces and moments of a uniform line load q (global axes, N per metre of
// unstretched pipe) on one beam element, formulation.md §2, eqs. (14)-(20):
//   F1 = F2 = L0 q / 2,   M1 = -M2 = (L0^2/12) E [0, -q.e3, q.e2] = (L0^2/12) e1 x q.
// The moments turn with the chord e1 = (x2 - x1)/|x2 - x1|, so they have a tangent.
#pragma once

#include <Eigen/Dense>

#include "module.h"

namespace pipelay {

// Adds -F_ext (the residual's sign) of load q on element e, and its tangent when the sink wants it.
void addUniformLineLoad(const EvaluationContext& context, int element, const Eigen::Vector3d& q,
                        ContributionSink& sink);
// The same for count (1 to Lanes::kCount) elements at once, load q[i] on elements[i], one per lane
// (lanes.h) into ContributionSink::addPairs.
void addUniformLineLoads(const EvaluationContext& context, const int* elements, int count,
                         const Eigen::Vector3d* q, ContributionSink& sink);

// A module's uniform line loads collected Lanes::kCount elements at a time (in the order they
// are added) for addUniformLineLoads; finish() adds the rest.
class UniformLineLoadBatch {
 public:
  UniformLineLoadBatch(const EvaluationContext& context, ContributionSink& sink)
      : context_(context), sink_(sink) {}
  void add(int element, const Eigen::Vector3d& q) {
    elements_[count_] = element;
    q_[count_] = q;
    if (++count_ == Lanes::kCount) finish();
  }
  void finish() {
    if (count_ > 0) addUniformLineLoads(context_, elements_, count_, q_, sink_);
    count_ = 0;
  }

 private:
  const EvaluationContext& context_;
  ContributionSink& sink_;
  int elements_[Lanes::kCount];
  Eigen::Vector3d q_[Lanes::kCount];
  int count_ = 0;
};

}  // namespace pipelay
