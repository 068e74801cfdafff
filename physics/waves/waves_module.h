// The `waves` module: the sea state of a scene (wave_field.h), a regular Airy wave or an
// irregular sea from a Pierson-Moskowitz (Hs, Tz) or JONSWAP (Hs, Tp, gamma) spectrum. It adds no
// force itself: the stage runner hands its field to the others through Environment::waves
// (hydrodynamics reads the water's motion, buoyancy and hydrodynamics the instantaneous surface,
// the vessel its response). At each time step's start it prepares the surface over every element
// once for all of them (Environment::stepSurface), so it must begin a step before they do.
#pragma once

#include "module.h"
#include "parameters.h"
#include "waves/step_surface.h"
#include "waves/wave_field.h"

namespace pipelay {

class Waves : public PhysicsModule {
 public:
  // Throws std::invalid_argument when the keys for the chosen `type` are missing.
  Waves(const ModuleParameters& parameters, const Environment& environment);
  std::string name() const override { return "waves"; }
  void addContributions(const EvaluationContext&, ContributionSink&) const override {}
  void beginStep(const EvaluationContext& context) override { surface_.prepare(context); }
  const WaveField& field() const { return field_; }
  const StepSurface& stepSurface() const { return surface_; }

 private:
  WaveField field_;
  StepSurface surface_;
};

}  // namespace pipelay
