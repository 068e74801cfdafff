// The `beam` module: internal forces of every element of every line (corotational_element.h), and
// the section forces engineers read: wall tension, bending moment, torsion and strain.
#pragma once

#include <vector>

#include "beam/corotational_element.h"
#include "module.h"

namespace pipelay {

class CorotationalBeam : public PhysicsModule {
 public:
  std::string name() const override { return "beam"; }
  // With EvaluationContext::stiffnessDamping a1 > 0 also Rayleigh's f_d = a1 K_t (v - v_rigid):
  // the tangent stiffness on the element's velocities less their rigid-body part (the least-squares
  // fit of a translation and a spin, rotations weighted by L^2), so that a tensioned pipe swinging
  // as a whole is not damped, as it would be by K_t v (K_t turns the axial force of a rigid
  // rotation). Its tangent is a1 velocityFactor K_t (I - P); the change of K_t and P with the
  // positions is neglected (it alters Newton's path, not the solution).
  void addContributions(const EvaluationContext& context, ContributionSink& sink) const override;
  bool elementWise() const override { return true; }
  void addElementResults(const EvaluationContext& context, ElementResults& results) const override;
  // Rejects states with an element end bent more than kMaxLocalRotation from its chord, or a nodal
  // triad turned more than kMaxFrameAngle from the element frame about any axis.
  std::string checkConverged(const EvaluationContext& context) const override;

  // The formulation is small-strain in the corotated frame and measures local rotations by their
  // sines, which alias past 90 degrees (150 reads as 30). An element end bent more than 1 rad
  // (57 degrees) from its chord, or a nodal triad more than 1.2 rad from the element frame about
  // any axis, means a mesh far too coarse for the curvature or a folded, spurious equilibrium.
  // (The paper's own 8.2 example bends 90 degrees over three elements: ends turn ~0.5 rad.)
  static constexpr double kMaxLocalRotation = 1.0;  // rad
  static constexpr double kMaxFrameAngle = 1.2;     // rad, nodal triad to element frame, any axis

 private:
  // The local state of c's elements (lastSections_[e]): computed once per state of an element's
  // nodes, eight at a time, because checkConverged and addElementResults read it at the same
  // accepted state, in every step of a dynamic stage (2 % of a J-lay time step for the second
  // evaluation). Kept with the nodes' state and the rest length it came from, and compared bit
  // for bit; like those two functions, for the stage's own thread only (evaluations, which may
  // run on two threads, do not use it).
  void refreshSections(const EvaluationContext& c) const;
  struct LastSection {
    bool known = false;
    ElementNodes nodes;
    double restLength = 0;
    BeamStiffness stiffness;
    CorotationalSection section;
  };
  mutable std::vector<LastSection> lastSections_;
  // Element e's evaluated response r with Rayleigh damping into the sink.
  void addDamped(const EvaluationContext& c, int e, const CorotationalResponse& r,
                 ContributionSink& sink) const;
  // The force element e resolves at its nodes (round-off) into the sink.
  void addRoundOff(const EvaluationContext& c, int e, ContributionSink& sink) const;
};

}  // namespace pipelay
