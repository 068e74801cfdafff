#include "line_load/line_load.h"

#include <stdexcept>

#include "distributed_load.h"

namespace pipelay {

LineLoad::LineLoad(const ModuleParameters& p, const Model& model)
    : q_(p.vector3("q")), loadedLine_(model.lines.size(), !p.has("lines")) {
  if (!p.has("lines")) return;
  for (const std::string& name : p.strings("lines")) {
    bool found = false;
    for (size_t i = 0; i < model.lines.size(); ++i)
      if (model.lines[i].name == name) loadedLine_[i] = found = true;
    if (!found) throw std::invalid_argument("modules.line_load.lines: no line named '" + name + "'");
  }
}

void LineLoad::addContributions(const EvaluationContext& c, ContributionSink& sink) const {
  // Lanes::kCount loaded elements at a time, in their order (distributed_load.h).
  int batch[Lanes::kCount];
  Eigen::Vector3d q[Lanes::kCount];
  int count = 0;
  for (int e : c.elements) {
    if (!loadedLine_[c.model.elements[e].line]) continue;
    batch[count] = e;
    q[count] = c.loadFactor * q_;
    if (++count == Lanes::kCount) {
      addUniformLineLoads(c, batch, count, q, sink);
      count = 0;
    }
  }
  if (count > 0) addUniformLineLoads(c, batch, count, q, sink);
}

}  // namespace pipelay
