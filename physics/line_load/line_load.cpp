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
  UniformLineLoadBatch batch(c, sink);
  for (int e : c.elements)
    if (loadedLine_[c.model.elements[e].line]) batch.add(e, c.loadFactor * q_);
  batch.finish();
}

}  // namespace pipelay
