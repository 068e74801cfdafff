// The surroundings every module may read: gravity, sea water, water depth. z is up; the still-water
// surface is at z = surfaceLevel and the seabed (flat, for now) at z = surfaceLevel - waterDepth.
#pragma once

namespace pipelay {

class WaveField;
class StepSurface;

struct Environment {
  double gravity = 9.81;         // m/s^2
  double waterDensity = 1025.0;  // kg/m^3
  double waterDepth = 0.0;       // m; 0 when the scene has no water
  double surfaceLevel = 0.0;     // z of the still-water surface, m
  // The sea state when the scene names a `waves` module (null: still water). Modules that see the
  // water's motion (hydrodynamics) read it; the instantaneous surface follows it.
  const WaveField* waves = nullptr;
  // The surface over every element during the current time step, prepared once per step by the
  // waves module for every module that needs it (step_surface.h); null without a waves module.
  const StepSurface* stepSurface = nullptr;
};

}  // namespace pipelay
