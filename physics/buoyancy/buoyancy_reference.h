// elementBuoyancy evaluated on forward-mode duals (dual.h): its first implementation, kept as the
// oracle the analytic one (buoyancy.cpp) is tested against. It follows buoyancy.h's terms line by
// line with no hand-derived derivative in it. About 3.5 times the analytic one's instructions in
// the paper's dynamic J-lay; not for production.
#pragma once

#include "buoyancy/buoyancy.h"

namespace pipelay {

// Same contract, inputs and outputs as elementBuoyancy.
Vector12d elementBuoyancyReference(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                   const Eigen::Vector3d& axis1, const Eigen::Vector3d& axis2,
                                   double qb, double surface, bool firstIsEnd, bool lastIsEnd,
                                   const BuoyancyOptions& options, Matrix12d* dF,
                                   double restLength = 0);

}  // namespace pipelay
