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

}  // namespace pipelay
