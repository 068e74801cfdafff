#include "vessel/vessel_module.h"

#include <stdexcept>

namespace pipelay {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Vessel::Vessel(const ModuleParameters& p, const Environment& environment)
    : hangOff_(p.has("hang_off") ? p.vector3("hang_off") : Eigen::Vector3d::Zero()),
      waves_(environment.waves) {
  placement_.reference = p.vector3("reference");
  placement_.heading = p.number("heading") * kPi / 180;
  placement_.speed = p.number("speed");
  if (waves_ && p.has("rao_file")) {
    table_ = RaoTable::readCsv(p.string("rao_file"));
  } else if (waves_) {
    if (!p.has("length") || !p.has("beam") || !p.has("draught"))
      throw std::invalid_argument("modules.vessel: give rao_file, or the box hull's length, beam "
                                  "and draught");
    BoxHull hull;
    hull.length = p.number("length");
    hull.beam = p.number("beam");
    hull.draught = p.number("draught");
    hull.kg = p.number("kg");
    hull.rollDamping = p.number("roll_damping");
    hull.gravity = environment.gravity;
    hull_ = hull;
  }
  build();
}

void Vessel::build() {
  if (!waves_) {  // still water: the vessel only moves ahead
    motion_ = std::make_unique<VesselMotion>(placement_);
    return;
  }
  RaoFunction rao = table_;
  if (hull_) {
    BoxHull hull = *hull_;
    hull.speed = placement_.speed;
    rao = boxRaoFunction(hull);
  }
  motion_ = std::make_unique<VesselMotion>(placement_, *waves_, rao);
}

void Vessel::changeSpeed(double speed, double t) {
  const Eigen::Vector3d here = motion_->meanReference(t);
  const Eigen::Vector3d ahead(std::cos(placement_.heading), std::sin(placement_.heading), 0);
  placement_.speed = speed;
  placement_.reference = here - speed * t * ahead;
  build();
}

void Vessel::saveState(ModuleState& state) const {
  state["reference"] = {placement_.reference.x(), placement_.reference.y(), placement_.reference.z()};
  state["speed"] = {placement_.speed};
}

void Vessel::restoreState(const ModuleState& state) {
  auto reference = state.find("reference");
  auto speed = state.find("speed");
  if (reference == state.end() || reference->second.size() != 3 || speed == state.end() ||
      speed->second.size() != 1)
    throw std::runtime_error("vessel: the checkpoint holds no vessel placement");
  placement_.reference = Eigen::Vector3d(reference->second.data());
  placement_.speed = speed->second[0];
  build();
}

}  // namespace pipelay
