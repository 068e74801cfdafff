// The `vessel` module: the lay vessel's motion in the scene's sea (vessel_motion.h), from an RAO
// table (CSV, format in vessel_motion.h) or, without one, the closed-form RAOs of a box hull. A
// boundary condition `follow_vessel: true` makes a node set follow the hang-off point (offset
// `hang_off` from the reference point, in vessel axes, turning with the vessel). No force of its own.
#pragma once

#include <memory>
#include <optional>

#include "module.h"
#include "parameters.h"
#include "vessel/vessel_motion.h"

namespace pipelay {

class Vessel : public PhysicsModule {
 public:
  Vessel(const ModuleParameters& parameters, const Environment& environment);
  std::string name() const override { return "vessel"; }
  void addContributions(const EvaluationContext&, ContributionSink&) const override {}
  // Where the hang-off point is at time t, global axes.
  Eigen::Vector3d hangOff(double t) const { return motion_->pointMotion(hangOff_, t).position; }
  // Its velocity and acceleration too.
  PointMotion hangOffMotion(double t) const { return motion_->pointMotion(hangOff_, t); }
  // From time t on the vessel moves ahead at `speed`, from where its mean position is then (a box
  // hull's RAOs are those of the new speed).
  void changeSpeed(double speed, double t);
  // The mean reference point at t = 0 and the speed (what changeSpeed changed).
  void saveState(ModuleState& state) const override;
  void restoreState(const ModuleState& state) override;

 private:
  void build();

  Eigen::Vector3d hangOff_;
  VesselPlacement placement_;
  const WaveField* waves_ = nullptr;
  std::optional<BoxHull> hull_;  // without an RAO table
  RaoFunction table_;            // from rao_file
  std::unique_ptr<VesselMotion> motion_;
};

}  // namespace pipelay
