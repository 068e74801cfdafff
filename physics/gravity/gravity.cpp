#include "gravity/gravity.h"

#include "distributed_load.h"

namespace pipelay {

void Gravity::addContributions(const EvaluationContext& c, ContributionSink& sink) const {
  int section = -1;  // q's section: the elements of a line share one
  Eigen::Vector3d q;
  UniformLineLoadBatch batch(c, sink);
  for (int e : c.elements) {
    const int s = c.model.elements[e].section;
    if (s != section) {
      section = s;
      q = {0, 0, -c.loadFactor * c.model.sections[s].totalMassPerLength() * c.environment.gravity};
    }
    batch.add(e, q);
  }
  batch.finish();
}

}  // namespace pipelay
