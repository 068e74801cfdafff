// The `gravity` module: weight of the pipe wall and its contents, q = -m g k per unit unstretched
// length, applied as the equivalent nodal forces and moments of distributed_load.h.
#pragma once

#include "module.h"

namespace pipelay {

class Gravity : public PhysicsModule {
 public:
  std::string name() const override { return "gravity"; }
  void addContributions(const EvaluationContext& context, ContributionSink& sink) const override;
  bool elementWise() const override { return true; }
};

}  // namespace pipelay
