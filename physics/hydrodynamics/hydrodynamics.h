// The `hydrodynamics` module: Morison's equation on every submerged element (morison.h) with the
// water's motion from the `waves` module (when the scene has one) plus a current profile; its
// drag damps (velocity derivatives join the tangent through EvaluationContext::velocityFactor) and
// its added mass rho C_a A (normal directions only) joins the mass matrix.
#pragma once

#include "hydrodynamics/morison.h"
#include "module.h"
#include "parameters.h"
#include "waves/step_surface.h"
#include "waves/wave_field.h"

namespace pipelay {

class Hydrodynamics : public PhysicsModule {
 public:
  Hydrodynamics(const ModuleParameters& parameters, const Model& model);
  std::string name() const override { return "hydrodynamics"; }
  void addContributions(const EvaluationContext& context, ContributionSink& sink) const override;
  bool elementWise() const override { return true; }
  // With a sea evaluated per step (WaveField::linearisedPerStep): the water's motion at each node
  // and the surface over each element, at the start configuration and the step's time.
  void beginStep(const EvaluationContext& context) override;

 private:
  // The water's motion at x from the waves (exact) and the current.
  WaterKinematics waterAt(const EvaluationContext& c, const Eigen::Vector3d& x) const;
  bool useStepSea(const EvaluationContext& c) const;
  // Node `node`'s water at x from the step's sea.
  WaterKinematics stepWater(const EvaluationContext& c, int node, const Eigen::Vector3d& x) const;

  double dragNormal_, addedMass_, dragTangential_;
  double diameterOverride_;  // 0: each section's outer diameter
  CurrentProfile current_;

  // The sea of the current step (see beginStep): per node the water's motion at the start point
  // (wave part only) and the surface over it. The surface over the elements is the waves module's
  // (Environment::stepSurface).
  double stepTime_ = -1;
  std::vector<Eigen::Vector3d> nodeStart_;
  std::vector<WaterKinematics> nodeWater_;
  std::vector<SurfacePoint> nodeSurface_;
  std::vector<int> stepNodes_;        // beginStep's: the nodes of the step's elements
  std::vector<char> stepNodeMarked_;  // and which nodes are among them
};

}  // namespace pipelay
