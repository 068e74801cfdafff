#include "waves/waves_module.h"

#include <stdexcept>

namespace pipelay {

namespace {

constexpr double kPi = 3.14159265358979323846;

double needed(const ModuleParameters& p, const std::string& key, const std::string& type) {
  if (!p.has(key))
    throw std::invalid_argument("modules.waves: type " + type + " needs `" + key + "`");
  return p.number(key);
}

}  // namespace

Waves::Waves(const ModuleParameters& p, const Environment& environment) {
  WaterColumn water;
  water.gravity = environment.gravity;
  water.surfaceLevel = environment.surfaceLevel;
  if (p.boolean("finite_depth")) {
    if (!(environment.waterDepth > 0))
      throw std::invalid_argument("modules.waves: finite_depth needs environment.water_depth");
    water.depth = environment.waterDepth;
  }
  const std::string type = p.string("type");
  const double direction = p.number("direction") * kPi / 180;
  if (type == "regular") {
    field_ = WaveField::regular(water, needed(p, "height", type), needed(p, "period", type),
                                direction, p.number("phase") * kPi / 180);
    field_.setRamp(p.number("ramp"));
    field_.setLinearisedPerStep(p.string("kinematics") == "per_step");
    return;
  }
  SpectrumDiscretisation d;
  d.components = static_cast<int>(p.number("components"));
  d.seed = static_cast<std::uint64_t>(p.number("seed"));
  d.omegaMin = p.has("omega_min") ? p.number("omega_min") : 0.0;
  d.omegaMax = p.has("omega_max") ? p.number("omega_max") : 0.0;
  d.randomFrequencies = p.boolean("random_frequencies");
  const WaveSpectrum spectrum =
      type == "pierson_moskowitz"
          ? WaveSpectrum::piersonMoskowitz(needed(p, "hs", type), needed(p, "tz", type))
          : WaveSpectrum::jonswap(needed(p, "hs", type), needed(p, "tp", type), p.number("gamma"));
  field_ = WaveField::irregular(water, spectrum, d, direction);
  field_.setRamp(p.number("ramp"));
  field_.setLinearisedPerStep(p.string("kinematics") == "per_step");
}

}  // namespace pipelay
