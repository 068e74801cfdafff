// The `waves` module: the sea state of a scene (wave_field.h), a regular Airy wave or an
// irregular sea from a Pierson-Moskowitz (Hs, Tz) or JONSWAP (Hs, Tp, gamma) spectrum. It adds no
// force itself: the stage runner hands its field to the others through Environment::waves
// (hydrodynamics reads the water's motion, buoyancy and hydrodynamics the instantaneous surface,
// the vessel its response).
#pragma once

#include "module.h"
#include "parameters.h"
#include "waves/wave_field.h"

namespace pipelay {

class Waves : public PhysicsModule {
 public:
  // Throws std::invalid_argument when the keys for the chosen `type` are missing.
  Waves(const ModuleParameters& parameters, const Environment& environment);
  std::string name() const override { return "waves"; }
  void addContributions(const EvaluationContext&, ContributionSink&) const override {}
  const WaveField& field() const { return field_; }

 private:
  WaveField field_;
};

}  // namespace pipelay
