#include "waves/step_surface.h"

namespace pipelay {

void StepSurface::prepare(const EvaluationContext& c) {
  time_ = -1;
  const WaveField* sea = c.environment.waves;
  if (!sea || !sea->linearisedPerStep()) return;
  middle_.assign(c.model.elementCount(), Eigen::Vector3d::Zero());
  surface_.assign(c.model.elementCount(), SurfacePoint());
  forRanges(c, static_cast<int>(c.elements.size()), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const int e = c.elements[i];
      const BeamElement& element = c.model.elements[e];
      middle_[e] = 0.5 * (c.configuration.position[element.node[0]] +
                          c.configuration.position[element.node[1]]);
      surface_[e] = sea->surface(middle_[e].x(), middle_[e].y(), c.time);
    }
  });
  time_ = c.time;
}

double StepSurface::over(const EvaluationContext& c, int element, const Eigen::Vector3d& middle) const {
  const WaveField* sea = c.environment.waves;
  if (!sea) return c.environment.surfaceLevel;
  if (time_ >= 0 && c.time == time_) return surfaceNear(surface_[element], middle_[element], middle);
  return sea->surfaceHeight(middle.x(), middle.y(), c.time);
}

}  // namespace pipelay
