#include "gravity/gravity.h"

#include "distributed_load.h"

namespace pipelay {

void Gravity::addContributions(const EvaluationContext& c, ContributionSink& sink) const {
  int section = -1;  // q's section: the elements of a line share one
  Eigen::Vector3d load;
  // Lanes::kCount elements at a time, in their order (distributed_load.h).
  int batch[Lanes::kCount];
  Eigen::Vector3d q[Lanes::kCount];
  int count = 0;
  for (int e : c.elements) {
    const int s = c.model.elements[e].section;
    if (s != section) {
      section = s;
      load = {0, 0, -c.loadFactor * c.model.sections[s].totalMassPerLength() * c.environment.gravity};
    }
    batch[count] = e;
    q[count] = load;
    if (++count == Lanes::kCount) {
      addUniformLineLoads(c, batch, count, q, sink);
      count = 0;
    }
  }
  if (count > 0) addUniformLineLoads(c, batch, count, q, sink);
}

}  // namespace pipelay
