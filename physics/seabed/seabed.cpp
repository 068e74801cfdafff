#include "seabed/seabed.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "vector3.h"

namespace pipelay {

namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

SeabedSurface SeabedSurface::flat(double z) {
  return plane(Eigen::Vector3d(0, 0, z), Eigen::Vector3d::UnitZ());
}

SeabedSurface SeabedSurface::plane(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  if (!(normal.z() > 0)) throw std::invalid_argument("seabed: plane_normal must point upwards");
  SeabedSurface s;
  s.plane_ = {point, normal.normalized()};
  return s;
}

SeabedSurface SeabedSurface::profile(double surface, const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction, std::vector<double> distance,
                                     std::vector<double> depth) {
  if (distance.size() < 2 || distance.size() != depth.size())
    throw std::invalid_argument("seabed: profile_distance and profile_depth need the same number "
                                "(at least 2) of points");
  for (size_t i = 1; i < distance.size(); ++i)
    if (!(distance[i] > distance[i - 1]))
      throw std::invalid_argument("seabed: profile_distance must increase");
  const Eigen::Vector3d horizontal(direction.x(), direction.y(), 0);
  if (horizontal.norm() < 1e-12)
    throw std::invalid_argument("seabed: profile_direction must have a horizontal part");
  SeabedSurface s;
  s.kind_ = Kind::Profile;
  s.surface_ = surface;
  s.origin_ = Eigen::Vector3d(origin.x(), origin.y(), 0);
  s.direction_ = horizontal.normalized();
  s.distance_ = std::move(distance);
  s.depth_ = std::move(depth);
  return s;
}

SeabedSurface::Plane SeabedSurface::planeUnder(const Eigen::Vector3d& x) const {
  if (kind_ == Kind::Plane) return plane_;
  // The profile segment under x (the end segments extend beyond the table).
  const double s = direction_.dot(x - origin_);
  size_t i = std::upper_bound(distance_.begin(), distance_.end(), s) - distance_.begin();
  i = std::clamp<size_t>(i, 1, distance_.size() - 1);
  const double s0 = distance_[i - 1], s1 = distance_[i];
  const double dzds = -(depth_[i] - depth_[i - 1]) / (s1 - s0);
  const double z = surface_ - depth_[i - 1] + dzds * (s - s0);
  const Eigen::Vector3d point = origin_ + s * direction_ + z * Eigen::Vector3d::UnitZ();
  return {point, (Eigen::Vector3d::UnitZ() - dzds * direction_).normalized()};
}

namespace {

// How far the surface of a pipe of that radius around x is above the plane: negative in contact.
double gapOf(const SeabedSurface::Plane& plane, const Eigen::Vector3d& x, double radius) {
  return dot3(plane.normal, x - plane.point) - radius;
}

}  // namespace

// Written out with its derivative (what dual numbers over x gave, without their arithmetic on
// constants' zero gradients). d(.) below is the gradient with respect to x.
NodeContact nodeContact(const Eigen::Vector3d& x, const SeabedSurface& seabed, double penalty,
                        double radius, const FrictionCoefficients& mu, const Eigen::Vector3d& anchor,
                        const Eigen::Vector3d& axial, const Eigen::Vector3d& lateral) {
  NodeContact out;
  const SeabedSurface::Plane plane = seabed.planeUnder(x);
  const Eigen::Vector3d& n = plane.normal;
  const double gap = gapOf(plane, x, radius);  // d(gap) = n
  if (gap >= 0) return out;

  // In contact: the penalty force along the normal, -p * gap.
  const double normalForce = -penalty * gap;
  const Eigen::Vector3d dNormalForce = -penalty * n;

  // Friction from the stick anchor; a direction without friction contributes no gap. The stick
  // force is -kappa (mu_a g_a a + mu_l g_l l), kappa = p (the paper's) or F_n / d_m; c_a, c_l below
  // are its coefficients of a and l.
  const Eigen::Vector3d g = x - anchor;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const double ga = mu.axial > 0 ? dot3(axial, g) : 0.0;
  const double gl = mu.lateral > 0 ? dot3(lateral, g) : 0.0;
  const Eigen::Vector3d& dga = mu.axial > 0 ? axial : zero;
  const Eigen::Vector3d& dgl = mu.lateral > 0 ? lateral : zero;
  const bool mobilised = mu.mobilisation > 0;
  const double kappa = mobilised ? normalForce * (1 / mu.mobilisation) : penalty;
  const Eigen::Vector3d dKappa = mobilised ? Eigen::Vector3d((1 / mu.mobilisation) * dNormalForce) : zero;
  const double sa = -kappa * mu.axial, sl = -kappa * mu.lateral;
  const double ca = sa * ga, cl = sl * gl;
  const Eigen::Vector3d dca = sa * dga + ga * (-mu.axial * dKappa);
  const Eigen::Vector3d dcl = sl * dgl + gl * (-mu.lateral * dKappa);
  const Eigen::Vector3d stick = ca * axial + cl * lateral;
  const Eigen::Matrix3d dStick = axial * dca.transpose() + lateral * dcl.transpose();

  out.force = normalForce * n;
  out.dForce = n * dNormalForce.transpose();
  const double slide = std::hypot(ga, gl);
  out.slipGap = ga * axial + gl * lateral;
  if (kappa * slide <= normalForce) {
    // Stick: a spring mu kappa to the anchor in each direction.
    out.force += stick;
    out.dForce += dStick;
  } else {
    // Slip: the stick force brought back radially (in mu-scaled axes) onto the slip ellipse,
    // scaled by F_n / (kappa |g|).
    const double length = std::sqrt(ga * ga + gl * gl);
    const Eigen::Vector3d dLength = (ga * dga + gl * dgl) / length;
    const double scaled = kappa * length;
    const Eigen::Vector3d dScaled = kappa * dLength + length * dKappa;
    const double ratio = normalForce / scaled;
    const Eigen::Vector3d dRatio = (dNormalForce - ratio * dScaled) / scaled;
    out.force += ratio * stick;
    out.dForce += ratio * dStick + stick * dRatio.transpose();
    out.slipping = true;
    out.slipGap *= ratio;
  }
  out.touching = true;
  out.normalForce = normalForce;
  return out;
}

Seabed::Seabed(const ModuleParameters& p, const Model& model, const Environment& environment)
    : penalty_(p.number("penalty")),
      radius_(model.nodeCount(), 0.0),
      onItsSpring_(model.nodeCount(), 0),
      anchor_(model.referencePosition),
      axial_(model.nodeCount()),
      lateral_(model.nodeCount()) {
  mu_.axial = p.number("axial_friction");
  mu_.lateral = p.number("lateral_friction");
  if (p.has("mobilisation_distance")) mu_.mobilisation = p.number("mobilisation_distance");
  const bool plane = p.has("plane_point") || p.has("plane_normal");
  const bool profile = p.has("profile_distance") || p.has("profile_depth");
  if (plane && profile)
    throw std::invalid_argument("modules.seabed: give a plane or a profile, not both");
  if (plane) {
    if (!p.has("plane_point") || !p.has("plane_normal"))
      throw std::invalid_argument("modules.seabed: a plane needs plane_point and plane_normal");
    surface_ = SeabedSurface::plane(p.vector3("plane_point"), p.vector3("plane_normal"));
  } else if (profile) {
    if (!p.has("profile_distance") || !p.has("profile_depth"))
      throw std::invalid_argument("modules.seabed: a profile needs profile_distance and profile_depth");
    const Eigen::Vector3d origin =
        p.has("profile_origin") ? p.vector3("profile_origin") : Eigen::Vector3d::Zero();
    const Eigen::Vector3d direction =
        p.has("profile_direction") ? p.vector3("profile_direction") : Eigen::Vector3d::UnitX();
    surface_ = SeabedSurface::profile(environment.surfaceLevel, origin, direction,
                                      p.numbers("profile_distance"), p.numbers("profile_depth"));
  } else {
    if (!(environment.waterDepth > 0))
      throw std::invalid_argument("modules.seabed: a flat seabed needs environment.water_depth");
    surface_ = SeabedSurface::flat(environment.surfaceLevel - environment.waterDepth);
  }
  std::vector<double> bending(model.nodeCount(), 0.0);  // per node: 12 EI / L^3, stiffest element
  for (const BeamElement& e : model.elements) {
    const PipeSection& section = model.sections[e.section];
    for (int node : e.node) {
      radius_[node] = std::max(radius_[node], 0.5 * section.outerDiameter);
      bending[node] = std::max(bending[node], 12 * section.EI / std::pow(e.restLength, 3));
    }
  }
  for (int n = 0; n < model.nodeCount(); ++n) onItsSpring_[n] = penalty_ > bending[n];
  const Configuration reference = Configuration::reference(model);
  const std::vector<int> none;
  const EvaluationContext context{model, reference, environment, none, 1.0};
  for (int n = 0; n < model.nodeCount(); ++n) refreshDirections(context, n);
}

void Seabed::refreshDirections(const EvaluationContext& c, int node) {
  // Axial: the pipe's axis laid onto the seabed plane; lateral: across it, in the plane.
  const Eigen::Vector3d x = c.configuration.position[node];
  const Eigen::Vector3d n = surface_.planeUnder(x).normal;
  Eigen::Vector3d a = c.configuration.rotation[node] * Eigen::Vector3d::UnitX();
  a -= a.dot(n) * n;
  if (a.norm() < 1e-9) a = n.unitOrthogonal();  // a vertical pipe: any direction will do
  axial_[node] = a.normalized();
  lateral_[node] = n.cross(axial_[node]);
}

double Seabed::normalForceAt(const EvaluationContext& c, int node) const {
  const Eigen::Vector3d& x = c.configuration.position[node];
  const double gap = gapOf(surface_.planeUnder(x), x, radius_[node]);
  return gap < 0 ? -penalty_ * gap : 0.0;  // nodeContact's normal force, without the friction
}

NodeContact Seabed::contactAt(const EvaluationContext& c, int node) const {
  return nodeContact(c.configuration.position[node], surface_, penalty_, radius_[node], mu_,
                     anchor_[node], axial_[node], lateral_[node]);
}

void Seabed::correctPrediction(const EvaluationContext& start, std::vector<double>& increment) const {
  // A node whose penalty spring is stiffer than the pipe's bending over its elements (12 EI / L^3:
  // 4.9e5 N/m for the 10 m elements of the dynamic J-lay against its 1e8) moves on that spring
  // alone, in a mode far above what the time step resolves (2 pi sqrt(m / p) = 0.02 s against
  // dt = 0.1 s). HHT damps such a mode by (1 + alpha) / (1 - alpha) per step with alternating
  // sign, so the normal velocity and acceleration of a node that barely touches alternate from
  // step to step, and the constant-acceleration predictor puts it up to a millimetre into the
  // seabed or above it, where it settles within microns: 1e5 N of penalty force at the first
  // iterate, whose Newton step overshoots and takes two or three new tangents more (a sixth of the
  // J-lay's steps). Along the normal such a node moves by its contact force's change over the
  // penalty: by its penetration when the force doubles or the node lifts off. So it is predicted
  // to move along the normal by at most its penetration, either way, in contact, and to come down
  // onto the seabed at most from above it. Where the pipe's bending is the stiffer (1 m elements
  // and shorter in the J-lay), the bending carries a node's normal motion, smoothly, and the
  // prediction stays: bounded there, it cost the 10^4-element J-lay (2 cm) a new tangent more
  // per step.
  for (int node = 0; node < start.model.nodeCount(); ++node) {
    if (!onItsSpring_[node]) continue;
    const Eigen::Vector3d& x = start.configuration.position[node];
    const SeabedSurface::Plane plane = surface_.planeUnder(x);
    const double gap = gapOf(plane, x, radius_[node]);
    Eigen::Map<Eigen::Vector3d> d(increment.data() + 6 * node);
    const double normal = plane.normal.dot(d);
    const double kept = gap < 0 ? std::clamp(normal, gap, -gap) : std::max(normal, -gap);
    d += (kept - normal) * plane.normal;
  }
}

void Seabed::addContributions(const EvaluationContext& c, ContributionSink& sink) const {
  // Each node of the elements in play once. The marks are per thread and kept from call to call,
  // only this call's nodes cleared, as in the hydrodynamics module: no allocation per evaluation.
  thread_local std::vector<char> seen;
  seen.resize(c.model.nodeCount());
  for (int e : c.elements)
    for (int node : c.model.elements[e].node) seen[node] = 0;
  const bool tangent = sink.wantsTangent();
  for (int e : c.elements) {
    for (int node : c.model.elements[e].node) {
      if (seen[node]) continue;
      seen[node] = 1;
      const NodeContact contact = contactAt(c, node);
      if (!contact.touching) continue;
      Vector6d r;
      r << -contact.force, 0, 0, 0;  // the residual carries -F_ext
      if (tangent) {
        Matrix6d K = Matrix6d::Zero();
        K.topLeftCorner<3, 3>() = -contact.dForce;
        sink.addNode(node, r, &K);
      } else {
        sink.addNode(node, r, nullptr);
      }
      sink.addRoundOff(node, 10 * 2.2e-16 * penalty_ * c.configuration.position[node].norm());
    }
  }
}

void Seabed::commit(const EvaluationContext& c) {
  for (int n = 0; n < c.model.nodeCount(); ++n) {
    const NodeContact contact = contactAt(c, n);
    const Eigen::Vector3d& x = c.configuration.position[n];
    // Sliding drags the anchor along, to where the spring sits on the slip limit; a node off the
    // seabed will touch down where it is.
    if (!contact.touching) anchor_[n] = x;
    else if (contact.slipping) anchor_[n] = x - contact.slipGap;
    refreshDirections(c, n);
  }
}

namespace {

std::vector<double> flatten(const std::vector<Eigen::Vector3d>& v) {
  std::vector<double> out;
  for (const Eigen::Vector3d& x : v) out.insert(out.end(), x.data(), x.data() + 3);
  return out;
}

void unflatten(const ModuleState& state, const std::string& key, std::vector<Eigen::Vector3d>& v) {
  auto it = state.find(key);
  if (it == state.end() || it->second.size() != 3 * v.size())
    throw std::runtime_error("seabed: the checkpoint's '" + key + "' does not hold 3 values for each of " +
                             std::to_string(v.size()) + " nodes");
  for (size_t n = 0; n < v.size(); ++n) v[n] = Eigen::Vector3d(it->second.data() + 3 * n);
}

}  // namespace

void Seabed::saveState(ModuleState& state) const {
  state["anchor"] = flatten(anchor_);
  state["axial"] = flatten(axial_);
  state["lateral"] = flatten(lateral_);
}

void Seabed::restoreState(const ModuleState& state) {
  unflatten(state, "anchor", anchor_);
  unflatten(state, "axial", axial_);
  unflatten(state, "lateral", lateral_);
}

void Seabed::addElementResults(const EvaluationContext& c, ElementResults& results) const {
  const int nodes = c.model.nodeCount();
  // Per node, kept from call to call (a dynamic stage reports at every step).
  force_.assign(nodes, 0.0);
  tributary_.assign(nodes, 0.0);
  for (int n = 0; n < nodes; ++n) force_[n] = normalForceAt(c, n);
  for (int e : c.elements)
    for (int node : c.model.elements[e].node) tributary_[node] += 0.5 * c.model.elements[e].restLength;
  std::vector<double>& perMetre =
      results.values[results.addColumn("seabed reaction", "N/m", c.model.elementCount())];
  for (int e : c.elements) {
    const BeamElement& element = c.model.elements[e];
    perMetre[e] = 0.5 * (force_[element.node[0]] / tributary_[element.node[0]] +
                         force_[element.node[1]] / tributary_[element.node[1]]);
  }
}

void Seabed::addSummary(const EvaluationContext& c, const std::vector<Vector6d>& reactions,
                        SummaryLines& lines) const {
  for (const Line& line : c.model.lines) {
    // The top: the last node of the line's last element in play (an A&R cable let go no longer
    // is the line's top).
    int top = -1;
    for (int e : c.elements)
      if (c.model.elements[e].line == static_cast<int>(&line - c.model.lines.data()))
        top = std::max(top, c.model.elements[e].node[1]);
    if (top < 0) continue;
    double total = 0;
    int touchdown = -1;  // the contact node nearest the top
    for (int n = line.firstNode; n <= top; ++n) {
      const double force = normalForceAt(c, n);
      total += force;
      if (force > 0) touchdown = n;
    }
    if (touchdown < 0) continue;
    const Eigen::Vector3d& xt = c.configuration.position[top];
    const Eigen::Vector3d& xd = c.configuration.position[touchdown];
    const Eigen::Vector3d axis = c.configuration.rotation[top] * Eigen::Vector3d::UnitX();
    double suspended = 0;
    for (int n = touchdown; n < top; ++n)
      suspended += (c.configuration.position[n + 1] - c.configuration.position[n]).norm();
    // Top tension: the support's pull along the pipe's axis, what the tensioner holds (and what
    // a cable-model tool reports); the whole reaction also carries the end's shear.
    lines.add(line.name, " top tension", reactions[top].head<3>().dot(axis) / 1e3, "kN");
    lines.add(line.name, " top reaction", reactions[top].head<3>().norm() / 1e3, "kN");
    lines.add(line.name, " departure angle",
              std::atan2(std::abs(axis.z()), std::hypot(axis.x(), axis.y())) * 180 / kPi, "deg");
    lines.add(line.name, " touchdown x", xd.x(), "m");
    lines.add(line.name, " touchdown node", double(touchdown), "");
    lines.add(line.name, " layback", std::hypot(xt.x() - xd.x(), xt.y() - xd.y()), "m");
    lines.add(line.name, " suspended length", suspended, "m");
    lines.add(line.name, " seabed reaction", total / 1e3, "kN");
  }
}

}  // namespace pipelay
