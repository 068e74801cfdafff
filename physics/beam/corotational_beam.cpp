#include "beam/corotational_beam.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "beam/corotational_element.h"

namespace pipelay {

namespace {

constexpr double kEpsilon = 2.220446049250313e-16;  // double precision unit round-off

ElementNodes nodesOf(const EvaluationContext& c, const BeamElement& element) {
  const int a = element.node[0], b = element.node[1];
  return {c.configuration.position[a], c.configuration.position[b], c.configuration.rotation[a],
          c.configuration.rotation[b]};
}

BeamStiffness stiffnessOf(const EvaluationContext& c, const BeamElement& element) {
  const PipeSection& section = c.model.sections[element.section];
  return {section.EA, section.EI, section.GJ};
}

bool sameNodes(const ElementNodes& a, const ElementNodes& b) {
  return a.x1 == b.x1 && a.x2 == b.x2 && a.q1.coeffs() == b.q1.coeffs() &&
         a.q2.coeffs() == b.q2.coeffs();
}

// I - P: removes from an element's nodal velocities [v1 w1 v2 w2] their rigid-body part.
Matrix12d deformationProjector(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2) {
  const Eigen::Vector3d middle = 0.5 * (x1 + x2);
  const double L2 = (x2 - x1).squaredNorm();
  Eigen::Matrix<double, 12, 6> R = Eigen::Matrix<double, 12, 6>::Zero();  // rigid modes [V, Omega]
  const Eigen::Vector3d arm[2] = {x1 - middle, x2 - middle};
  for (int i = 0; i < 2; ++i) {
    R.block<3, 3>(6 * i, 0).setIdentity();
    R.block<3, 3>(6 * i, 3) = -skew(arm[i]);  // v = V + Omega x r
    R.block<3, 3>(6 * i + 3, 3).setIdentity();
  }
  Vector12d w = Vector12d::Ones();
  w.segment<3>(3).setConstant(L2);
  w.segment<3>(9).setConstant(L2);
  const Eigen::Matrix<double, 6, 12> RtW = R.transpose() * w.asDiagonal();
  const Eigen::Matrix<double, 6, 6> RtWR = RtW * R;
  return Matrix12d::Identity() - R * RtWR.ldlt().solve(RtW);
}

}  // namespace

void CorotationalBeam::addContributions(const EvaluationContext& c, ContributionSink& sink) const {
  const double a1 = c.stiffnessDamping;
  const bool wantTangent = sink.wantsTangent();  // a virtual call, the same for every element
  // kElementLanes elements at a time, in their order (corotational_element.h).
  ElementNodes nodes[kElementLanes];
  double restLength[kElementLanes];
  BeamStiffness stiffness[kElementLanes];
  int nodeA[kElementLanes], nodeB[kElementLanes];
  const int count = static_cast<int>(c.elements.size());
  for (int first = 0; first < count; first += kElementLanes) {
    const int batch = std::min(kElementLanes, count - first);
    for (int i = 0; i < batch; ++i) {
      const BeamElement& element = c.model.elements[c.elements[first + i]];
      nodes[i] = nodesOf(c, element);
      restLength[i] = element.restLength;
      stiffness[i] = stiffnessOf(c, element);
      nodeA[i] = element.node[0];
      nodeB[i] = element.node[1];
    }
    if (a1 > 0) {  // Rayleigh damping: element by element
      CorotationalResponse response[kElementLanes];
      evaluateCorotationalElements(batch, nodes, restLength, stiffness, true, response);
      for (int i = 0; i < batch; ++i) addDamped(c, c.elements[first + i], response[i], sink);
    } else {
      CorotationalResponseOf<Lanes> response;
      evaluateCorotationalElements(batch, nodes, restLength, stiffness, wantTangent, response);
      sink.addPairs(batch, nodeA, nodeB, response.force.data(),
                    wantTangent ? response.tangent.data() : nullptr);
    }
    for (int i = 0; i < batch; ++i) addRoundOff(c, c.elements[first + i], sink);
  }
}

void CorotationalBeam::addDamped(const EvaluationContext& c, int e, const CorotationalResponse& r,
                                 ContributionSink& sink) const {
  const double a1 = c.stiffnessDamping;
  const BeamElement& element = c.model.elements[e];
  const int a = element.node[0], b = element.node[1];
  const Matrix12d damping = a1 * r.tangent *
      deformationProjector(c.configuration.position[a], c.configuration.position[b]);
  Vector12d v;
  v << c.configuration.velocity[a], c.configuration.velocity[b];
  const Vector12d force = r.force + damping * v;
  const Matrix12d tangent = r.tangent + c.velocityFactor * damping;
  sink.addPair(a, b, force, sink.wantsTangent() ? &tangent : nullptr);
}

void CorotationalBeam::addRoundOff(const EvaluationContext& c, int e, ContributionSink& sink) const {
  const BeamElement& element = c.model.elements[e];
  const int a = element.node[0], b = element.node[1];
  // The element resolves its nodes' positions only to 1e-16 of the coordinates: a stiff element
  // far from the origin cannot balance forces below its stiffness times that (10 ulps for
  // safety). The stiffer of axial EA/L0 and transverse 12 EI/L0^3, which is the larger for
  // elements shorter than sqrt(12 I/A) (0.37 m for the paper's pipe).
  const PipeSection& section = c.model.sections[element.section];
  const double reach = c.configuration.position[a].norm() + c.configuration.position[b].norm() +
                       element.restLength;
  const double L0 = element.restLength;
  const double stiffness = std::max(section.EA / L0, 12 * section.EI / (L0 * L0 * L0));
  const double roundOff = 10 * kEpsilon * stiffness * reach;
  sink.addRoundOff(a, roundOff);
  sink.addRoundOff(b, roundOff);
}

void CorotationalBeam::refreshSections(const EvaluationContext& c) const {
  if (static_cast<int>(lastSections_.size()) != c.model.elementCount())
    lastSections_.assign(c.model.elementCount(), {});
  // The stale ones, kElementLanes at a time.
  int stale[kElementLanes];
  ElementNodes nodes[kElementLanes];
  double restLength[kElementLanes];
  BeamStiffness stiffness[kElementLanes];
  CorotationalSection section[kElementLanes];
  int count = 0;
  const auto evaluate = [&] {
    evaluateCorotationalSections(count, nodes, restLength, stiffness, section);
    for (int i = 0; i < count; ++i) {
      LastSection& last = lastSections_[stale[i]];
      last.section = section[i];
      last.nodes = nodes[i];
      last.restLength = restLength[i];
      last.stiffness = stiffness[i];
      last.known = true;
    }
    count = 0;
  };
  for (int e : c.elements) {
    const BeamElement& element = c.model.elements[e];
    const ElementNodes x = nodesOf(c, element);
    const BeamStiffness k = stiffnessOf(c, element);
    const LastSection& last = lastSections_[e];
    if (last.known && sameNodes(last.nodes, x) && last.restLength == element.restLength &&
        last.stiffness.EA == k.EA && last.stiffness.EI == k.EI && last.stiffness.GJ == k.GJ)
      continue;
    stale[count] = e;
    nodes[count] = x;
    restLength[count] = element.restLength;
    stiffness[count] = k;
    if (++count == kElementLanes) evaluate();
  }
  if (count > 0) evaluate();
}

std::string CorotationalBeam::checkConverged(const EvaluationContext& c) const {
  // The angle of a rotation is acos((trace - 1) / 2): compared by its cosine, without an acos per
  // node at every accepted step.
  static const double minCosine = std::cos(kMaxFrameAngle);
  refreshSections(c);
  for (int e : c.elements) {
    // A cable's bending stiffness only steadies the solve: how its ends turn does not matter.
    if (c.model.sections[c.model.elements[e].section].cable) continue;
    const CorotationalSection& r = lastSections_[e].section;
    // The sines of (3) alias: a triad turned 150 degrees from the element frame reads as 30. Past
    // 90 degrees between a nodal triad and the frame the element is not a pipe any more.
    const BeamElement& element = c.model.elements[e];
    for (int node : element.node) {
      // trace(E^T T) without the rest of the product.
      const double trace = r.frame.cwiseProduct(c.configuration.rotation[node].toRotationMatrix()).sum();
      const double cosine = std::clamp(0.5 * (trace - 1.0), -1.0, 1.0);
      if (cosine >= minCosine) continue;
      const double angle = std::acos(cosine);
      return "beam: element " + std::to_string(e) + " has node " + std::to_string(node) +
             " turned " + std::to_string(angle) + " rad from the element frame: a folded, "
             "spurious equilibrium (refine the mesh or the load steps)";
    }
    const Vector7d& d = r.localDeformation;
    const double worst = std::max({std::abs(d[1]), std::abs(d[2]), std::abs(d[5]), std::abs(d[6])});
    if (worst > kMaxLocalRotation)
      return "beam: element " + std::to_string(e) + " has an end turned " + std::to_string(worst) +
             " rad from its chord (limit " + std::to_string(kMaxLocalRotation) +
             "): the mesh is too coarse for this curvature, or the step found a kinked equilibrium";
  }
  return {};
}

void CorotationalBeam::addElementResults(const EvaluationContext& c, ElementResults& results) const {
  const int n = c.model.elementCount();
  const int tension = results.addColumn("wall tension", "N", n);
  const int torsion = results.addColumn("torsion", "N m", n);
  const int moment1 = results.addColumn("bending moment node 1", "N m", n);
  const int moment2 = results.addColumn("bending moment node 2", "N m", n);
  const int curvature = results.addColumn("curvature", "1/m", n);
  const int strain = results.addColumn("strain", "-", n);
  std::vector<std::vector<double>>& v = results.values;
  refreshSections(c);
  for (int e : c.elements) {  // released elements report zeros
    const CorotationalSection& r = lastSections_[e].section;
    const PipeSection& section = c.model.sections[c.model.elements[e].section];
    const Vector7d& f = r.localForce;
    v[tension][e] = f[3];
    v[torsion][e] = f[4];  // twisting moment carried by the element (at its second node)
    // Bending moments in the element at each end: the local forces are those the element exerts
    // on its nodes' rotations, so the section moment at node 1 is -f, at node 2 +f.
    v[moment1][e] = std::hypot(f[1], f[2]);
    v[moment2][e] = std::hypot(f[5], f[6]);
    const double maxMoment = std::max(v[moment1][e], v[moment2][e]);
    v[curvature][e] = section.EI > 0 ? maxMoment / section.EI : 0.0;
    // The paper's "maximum strain": axial strain plus the bending strain at the outer fibre (not
    // for a cable: its wires do not bend as one section).
    v[strain][e] = f[3] / section.EA + (section.cable ? 0.0 : 0.5 * section.outerDiameter * v[curvature][e]);
  }
}

}  // namespace pipelay
