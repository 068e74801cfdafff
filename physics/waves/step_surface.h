// The water surface over each element's middle during a time step, for the modules that need it
// (buoyancy, hydrodynamics): still water without waves; with waves either exact at every iterate or,
// when the sea is linearised per step (WaveField::linearisedPerStep), the height and slope over the
// start configuration's middles at the step's time, to first order in the middle's motion. The
// waves module prepares one StepSurface per step (Environment::stepSurface) for all of them.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "module.h"
#include "waves/wave_field.h"

namespace pipelay {

class StepSurface {
 public:
  // At the start of a step (PhysicsModule::beginStep): the surface over every local element.
  void prepare(const EvaluationContext& start);
  // z of the surface over element `element`, whose middle is now at `middle`.
  double over(const EvaluationContext& c, int element, const Eigen::Vector3d& middle) const;

 private:
  double time_ = -1;  // the prepared step's time; -1: none
  std::vector<Eigen::Vector3d> middle_;
  std::vector<SurfacePoint> surface_;
};

// z of the surface over element `element` (middle now at `middle`) in context c: the step's
// prepared surface when there is one, else the sea's exact one, else still water.
inline double surfaceOverElement(const EvaluationContext& c, int element,
                                 const Eigen::Vector3d& middle) {
  if (c.environment.stepSurface) return c.environment.stepSurface->over(c, element, middle);
  if (c.environment.waves) return c.environment.waves->surfaceHeight(middle.x(), middle.y(), c.time);
  return c.environment.surfaceLevel;
}

// First order about `from`: the height of a surface point s (taken at `from`) under x.
inline double surfaceNear(const SurfacePoint& s, const Eigen::Vector3d& from,
                          const Eigen::Vector3d& x) {
  return s.height + s.slope.dot((x - from).head<2>());
}

}  // namespace pipelay
