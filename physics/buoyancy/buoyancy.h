// The `buoyancy` module: the water's pressure on the pipe's outer surface (and the contents' on its
// bore), integrated over straight elements joined at angles, after Yazdchi with the two additions
// of de Vries et al. (formulation.md §3):
//   F_b1  distributed pressure on the element, q_b (k - (k.e1) e1) per metre, with the partial-
//         submersion factors b1, b2 and the paper's new buoyancy moments bm1, bm2 (switchable);
//   F_b2  curvature: the lateral surface gained or lost where elements meet at an angle;
//   F_b3  capped ends at the first and last node of every line;
//   F_b4  the paper's area-mismatch force: the true (mitred) end faces against the assumed ones
//         (switchable).
// q_b = (A_o rho_w - A_i rho_i) g, and h_i is node i's depth below the water surface.
//
// Two choices where the paper is open, both so that a fully submerged line of ANY shape gets
// exactly Archimedes' force q_b L k (tests/buoyancy_test.cpp checks 1e-9):
//  - F_b2 at node 1 is q_b h1 (e1 - t1 / (t1.e1)), the exact lateral-surface change for a cut
//    perpendicular to the nodal axis t1. For planar bending this is the paper's
//    q_b h1 (tan(theta1) e3 - tan(phi1) e2); out of plane it differs at second order, where the
//    paper's sines of (3) stop being the angles of the cut.
//  - The capped end pushes along the end node's axis t1 (the end face is perpendicular to the pipe's
//    end tangent), not along the last chord e1.
// Pressure terms use h_i only where node i is submerged; elements in air get nothing.
//
// `model: effective_tension` instead puts Archimedes' force on each element's wet part as a
// vertical load, q_b L k with the same submersion factors and moments, and nothing at the nodes:
// the effective-tension formulation of cable and riser codes (Sparks). The beam's axial force is
// then the effective tension (the module reports the wall tension as T_e - q_b h). A conservative
// load: no follower end caps, and a joint of two sections (pipe and A&R cable) needs nothing
// special; the wall strain it implies differs by q_b h / EA (1e-5 for the J-lay pipe). Tested:
// Archimedes for any shape and across joints, its tangent, and the paper's static J-lay (top
// tension within 1e-5 of the pressure model's). The installation scenes use it. (Their released
// pipe used to go on oscillating on the seabed with it: that was the HHT-averaged contact force,
// see PhysicsModule::actsAtStepEnd, not this model.)
#pragma once

#include <vector>

#include "module.h"
#include "parameters.h"
#include "waves/step_surface.h"

namespace pipelay {

struct BuoyancyOptions {
  bool moments = true;       // the paper's buoyancy moments (bm1, bm2 in F_b1)
  bool areaMismatch = true;  // F_b4
  bool cappedEnds = true;    // F_b3 at the line ends (false: open ends, as the paper's 8.1 figure)
  bool effectiveTension = false;  // a vertical q_b L k per element instead of the pressure terms
};

// The buoyancy force (external, N and N m) on one element's nodes [F1 M1 F2 M2], and when dF is
// given its derivative with respect to [du1 w1 du2 w2] (w: spins). qb: N/m; surface: z of the
// water surface; firstIsEnd/lastIsEnd: the element's nodes are capped pipe ends; restLength: the
// effective-tension model's reference length (0: the current one). The derivative is analytic
// (buoyancy.cpp); buoyancy_reference.cpp, on dual numbers, is its oracle in the tests.
Vector12d elementBuoyancy(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                          const Eigen::Vector3d& axis1, const Eigen::Vector3d& axis2, double qb,
                          double surface, bool firstIsEnd, bool lastIsEnd,
                          const BuoyancyOptions& options, Matrix12d* dF,
                          double restLength = 0);

// elementBuoyancy for up to kBuoyancyLanes elements at once (count of them, 1 to 8), one per
// AVX-512 lane (lanes.h): force[i] and, when dF is given, dF[i] for elements[i], the same to
// round-off (the compiler may fuse a multiply and an add in one and not the other). Every element
// needs its rest length (> 0).
struct BuoyancyElement {
  Eigen::Vector3d x1, x2, axis1, axis2;
  double qb = 0, surface = 0;
  bool firstIsEnd = false, lastIsEnd = false;
  double restLength = 0;
};
constexpr int kBuoyancyLanes = 8;
void elementBuoyancies(int count, const BuoyancyElement* elements, const BuoyancyOptions& options,
                       Vector12d* force, Matrix12d* dF);
// The same left in lanes, element i in lane i (what the buoyancy module hands to
// ContributionSink::addPairs without unpacking it).
void elementBuoyancies(int count, const BuoyancyElement* elements, const BuoyancyOptions& options,
                       Vector12Lanes& force, Matrix12Lanes* dF);

class Buoyancy : public PhysicsModule {
 public:
  Buoyancy(const ModuleParameters& parameters, const Model& model);
  std::string name() const override { return "buoyancy"; }
  void addContributions(const EvaluationContext& context, ContributionSink& sink) const override;
  bool elementWise() const override { return true; }
  // "effective tension": the wall tension the beam reports plus q_b h at the element's middle,
  // T_e = T_w + p_e A_o - p_i A_i (Sparks): what a cable-model tool calls the tension.
  void addElementResults(const EvaluationContext& context, ElementResults& results) const override;

 private:
  BuoyancyOptions options_;
  // Per node: first / last node of a line: where F_b3 (capped ends) acts. Not at a joint of two
  // sections (a pipe and its A&R cable), whose step would carry P (A_1 - A_2) along the axis, nor
  // at an end left by a release: put there as a follower load along the nodal axis, as F_b3 is,
  // it made a pipe end free on the seabed flutter (Beck's column: the follower force ~40 kN at
  // 50 m exceeds 20 EI / L^2) in the lay-down scene. Known gap: a conservative form is needed.
  std::vector<char> lineStart_, lineEnd_;
};

}  // namespace pipelay
