// elementMorison evaluated on forward-mode duals (dual.h): its first implementation, kept as the
// oracle the analytic one (morison.cpp) is tested against. It follows morison.h's formulas line by
// line with no hand-derived derivative in it. About 2.2 times the analytic one's instructions in
// the paper's dynamic J-lay; not for production.
#pragma once

#include "hydrodynamics/morison.h"

namespace pipelay {

// Same contract, inputs and outputs as elementMorison.
Vector12d elementMorisonReference(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                  const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                                  const WaterKinematics& water1, const WaterKinematics& water2,
                                  const MorisonCoefficients& c, double surface, Matrix12d* dFdx,
                                  Matrix12d* dFdv);

}  // namespace pipelay
