#include "hydrodynamics/hydrodynamics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "waves/wave_field.h"

namespace pipelay {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Hydrodynamics::Hydrodynamics(const ModuleParameters& p, const Model&)
    : dragNormal_(p.number("drag_coefficient")),
      addedMass_(p.number("added_mass_coefficient")),
      dragTangential_(p.number("tangential_drag_coefficient")),
      diameterOverride_(p.has("hydrodynamic_diameter") ? p.number("hydrodynamic_diameter") : 0.0) {
  if (p.has("current_depths")) {
    const std::vector<double> depth = p.numbers("current_depths");
    const std::vector<double> speed = p.numbers("current_speeds");
    const std::vector<double> direction = p.numbers("current_directions");
    if (speed.size() != depth.size() || direction.size() != depth.size())
      throw std::invalid_argument("modules.hydrodynamics: current_depths, current_speeds and "
                                  "current_directions need the same number of values");
    std::vector<CurrentProfile::Point> points;
    for (size_t i = 0; i < depth.size(); ++i)
      points.push_back({depth[i], speed[i], direction[i] * kPi / 180});
    current_ = CurrentProfile(points);
  } else if (p.number("current_speed") != 0) {
    current_ = CurrentProfile::uniform(p.number("current_speed"),
                                       p.number("current_direction") * kPi / 180);
  }
}

WaterKinematics Hydrodynamics::waterAt(const EvaluationContext& c, const Eigen::Vector3d& x) const {
  WaterKinematics w;
  if (c.environment.waves) {
    // Above the local surface the wave field has no water; Morison's wet fraction decides what is
    // wet (over the element's middle), so give every node the water's motion just below its own
    // surface: continuous as nodes cross it.
    SurfacePoint surface;
    const WaveKinematics k = c.environment.waves->kinematicsBelowSurface(x, c.time, surface);
    w.velocity = k.velocity;
    w.acceleration = k.acceleration;
    w.velocityGradient = k.velocityGradient;
    w.accelerationGradient = k.accelerationGradient;
  }
  if (!current_.empty()) {
    w.velocity += current_.velocityAt(x.z(), c.environment.surfaceLevel);
    w.velocityGradient += current_.velocityGradientAt(x.z(), c.environment.surfaceLevel);
  }
  return w;
}

void Hydrodynamics::beginStep(const EvaluationContext& c) {
  stepTime_ = -1;
  if (!c.environment.waves || !c.environment.waves->linearisedPerStep()) return;
  const WaveField& sea = *c.environment.waves;
  const int nodes = c.model.nodeCount();
  nodeStart_.assign(nodes, Eigen::Vector3d::Zero());
  nodeWater_.assign(nodes, WaterKinematics());
  nodeSurface_.assign(nodes, SurfacePoint());
  // The nodes of the step's elements, each once; then the sea at each (every component at every
  // node: the step's largest cost outside the evaluations), split between the threads.
  stepNodes_.clear();
  stepNodeMarked_.assign(nodes, 0);
  for (int e : c.elements)
    for (int node : c.model.elements[e].node)
      if (!stepNodeMarked_[node]) {
        stepNodeMarked_[node] = 1;
        stepNodes_.push_back(node);
      }
  forRanges(c, static_cast<int>(stepNodes_.size()), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const int node = stepNodes_[i];
      const Eigen::Vector3d& x = c.configuration.position[node];
      nodeStart_[node] = x;
      const WaveKinematics k = sea.kinematicsBelowSurface(x, c.time, nodeSurface_[node]);
      nodeWater_[node] = {k.velocity, k.acceleration, k.velocityGradient, k.accelerationGradient};
    }
  });
  stepTime_ = c.time;
}

bool Hydrodynamics::useStepSea(const EvaluationContext& c) const {
  return c.environment.waves && stepTime_ >= 0 && c.time == stepTime_;
}

WaterKinematics Hydrodynamics::stepWater(const EvaluationContext& c, int node,
                                         const Eigen::Vector3d& x) const {
  // First order about the start point, the node kept just below its (linearised) surface as in
  // waterAt; the gradients stay those of the start point.
  const Eigen::Vector3d& x0 = nodeStart_[node];
  Eigen::Vector3d below = x;
  below.z() = std::min(x.z(), surfaceNear(nodeSurface_[node], x0, x) - 1e-9);
  Eigen::Vector3d below0 = x0;
  below0.z() = std::min(x0.z(), nodeSurface_[node].height - 1e-9);
  WaterKinematics w = nodeWater_[node];
  w.velocity += w.velocityGradient * (below - below0);
  w.acceleration += w.accelerationGradient * (below - below0);
  if (!current_.empty()) {
    w.velocity += current_.velocityAt(x.z(), c.environment.surfaceLevel);
    w.velocityGradient += current_.velocityGradientAt(x.z(), c.environment.surfaceLevel);
  }
  return w;
}

void Hydrodynamics::addContributions(const EvaluationContext& c, ContributionSink& sink) const {
  const bool tangent = sink.wantsTangent();
  // The water's motion once per node of the call (two elements share each node; a sea of many
  // components makes this the module's main cost; a node where two chunks of elements meet is
  // done once for each). Per thread, kept from call to call, and only this call's nodes marked
  // unknown: the assembly calls the module on a few elements at a time (elementWise), and
  // allocated and zeroed per call these cost 1.9 MB of memory traffic at 10^4 elements.
  thread_local std::vector<WaterKinematics> water;
  thread_local std::vector<char> known;
  water.resize(c.model.nodeCount());
  known.resize(c.model.nodeCount());
  for (int e : c.elements)
    for (int node : c.model.elements[e].node) known[node] = 0;
  const bool stepSea = useStepSea(c);
  auto waterOf = [&](int node) -> const WaterKinematics& {
    if (!known[node]) {
      const Eigen::Vector3d& x = c.configuration.position[node];
      water[node] = stepSea ? stepWater(c, node, x) : waterAt(c, x);
      known[node] = 1;
    }
    return water[node];
  };
  MorisonCoefficients k;
  k.waterDensity = c.environment.waterDensity;
  k.dragNormal = dragNormal_;
  k.addedMass = addedMass_;
  k.dragTangential = dragTangential_;
  // kMorisonLanes elements at a time, in their order (morison.h).
  MorisonElement batch[kMorisonLanes];
  int nodeA[kMorisonLanes], nodeB[kMorisonLanes];
  Vector12Lanes residual;
  Matrix12Lanes K;
  AddedMassBlocks addedMass[kMorisonLanes];
  const int count = static_cast<int>(c.elements.size());
  for (int first = 0; first < count; first += kMorisonLanes) {
    const int size = std::min(kMorisonLanes, count - first);
    for (int i = 0; i < size; ++i) {
      const int e = c.elements[first + i];
      const BeamElement& element = c.model.elements[e];
      const int a = element.node[0], b = element.node[1];
      nodeA[i] = a;
      nodeB[i] = b;
      MorisonElement& m = batch[i];
      m.x1 = c.configuration.position[a];
      m.x2 = c.configuration.position[b];
      m.v1 = c.configuration.velocity[a].head<3>();
      m.v2 = c.configuration.velocity[b].head<3>();
      m.water1 = &waterOf(a);
      m.water2 = &waterOf(b);
      k.diameter = diameterOverride_ > 0 ? diameterOverride_ : c.model.sections[element.section].outerDiameter;
      m.coefficients = k;
      // The water surface over the element's middle: the wave's, or still water.
      m.surface = surfaceOverElement(c, e, 0.5 * (m.x1 + m.x2));
    }
    elementMorisonResiduals(size, batch, c.velocityFactor, residual, tangent ? &K : nullptr,
                            addedMass_ > 0 ? addedMass : nullptr);
    sink.addPairs(size, nodeA, nodeB, residual.data(), tangent ? K.data() : nullptr);
    if (addedMass_ > 0)
      for (int i = 0; i < size; ++i) {
        sink.addNodeMass(nodeA[i], addedMass[i].node1);
        sink.addNodeMass(nodeB[i], addedMass[i].node2);
      }
  }
}

}  // namespace pipelay
