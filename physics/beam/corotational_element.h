// One corotational beam element after Crisfield (formulation.md §1): two nodes with triads T and U,
// an element frame E from the chord and the mean nodal rotation, seven local DOF
// d_l = [psi1 theta1 phi1 u_l psi2 theta2 phi2] and the linear local stiffness K_l of (5).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "lanes.h"

namespace pipelay {

using Vector7d = Eigen::Matrix<double, 7, 1>;

// The types below are templates over the scalar S so that one kernel serves one element (S =
// double, the names without "Of") and eight at once (S = Lanes, lanes.h: element i in lane i).
template <typename S>
struct BeamStiffnessOf {
  S EA = S(0), EI = S(0), GJ = S(0);
};
using BeamStiffness = BeamStiffnessOf<double>;

template <typename S>
struct ElementNodesOf {
  Eigen::Matrix<S, 3, 1> x1, x2;     // current positions
  Eigen::Quaternion<S> q1, q2;       // current nodal triads
};
using ElementNodes = ElementNodesOf<double>;

// The element's local state: what its section forces and the checks of a converged state read.
template <typename S>
struct CorotationalSectionOf {
  Eigen::Matrix<S, 7, 1> localDeformation;  // d_l
  Eigen::Matrix<S, 7, 1> localForce;        // K_l d_l: [Mx1 My1 Mz1 N Mx2 My2 Mz2]
  Eigen::Matrix<S, 3, 3> frame;             // element triad E = [e1 e2 e3]
  S length = S(0);                          // current chord length L
};
using CorotationalSection = CorotationalSectionOf<double>;

template <typename S>
struct CorotationalResponseOf : CorotationalSectionOf<S> {
  Eigen::Matrix<S, 12, 1> force;  // internal force F = B^T K_l d_l, [F1 M1 F2 M2]
  // dF w.r.t. [du1 w1 du2 w2] (w: spins), if requested; row-major like Matrix12d (module.h), as
  // which the beam module hands it to the assembly.
  Eigen::Matrix<S, 12, 12, Eigen::RowMajor> tangent;
};
using CorotationalResponse = CorotationalResponseOf<double>;

// The local rotations (3) come out of the arcsine of half the triad mismatch, so they are defined
// for |angle| < 90 degrees between a nodal triad and the element frame: far beyond the small local
// rotations a reasonable mesh sees. Throws std::domain_error past that (a mesh too coarse for the
// deformation, or a diverging iterate), which the solver reports as a failed step.
CorotationalResponse evaluateCorotationalElement(const ElementNodes& nodes, double restLength,
                                                 const BeamStiffness& stiffness, bool wantTangent);

// Up to kElementLanes elements at once (count of them, 1 to 8), each as evaluateCorotationalElement
// would (to round-off: the same operations, which the compiler may fuse differently), about three
// times faster per element with AVX-512 (tools/benchmarks/element_benchmark.cpp). Throws
// std::domain_error when any of them is out of range.
constexpr int kElementLanes = 8;
void evaluateCorotationalElements(int count, const ElementNodes* nodes, const double* restLength,
                                  const BeamStiffness* stiffness, bool wantTangent,
                                  CorotationalResponse* out);
// The same left in lanes, element i in lane i of out (lanes from count on: the first element's):
// what the beam module hands to ContributionSink::addPairs without unpacking it.
void evaluateCorotationalElements(int count, const ElementNodes* nodes, const double* restLength,
                                  const BeamStiffness* stiffness, bool wantTangent,
                                  CorotationalResponseOf<Lanes>& out);

// The local state alone, without the nodal forces (which cost as much again): for results and
// checks. The same values, bit for bit, as evaluateCorotationalElement's; the same domain.
CorotationalSection evaluateCorotationalSection(const ElementNodes& nodes, double restLength,
                                                const BeamStiffness& stiffness);
// The same for up to kElementLanes elements at once, as evaluateCorotationalElements.
void evaluateCorotationalSections(int count, const ElementNodes* nodes, const double* restLength,
                                  const BeamStiffness* stiffness, CorotationalSection* out);

}  // namespace pipelay
