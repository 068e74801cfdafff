// One corotational beam element after Crisfield (formulation.md §1): two nodes with triads T and U,
// an element frame E from the chord and the mean nodal rotation, seven local DOF
// d_l = [psi1 theta1 phi1 u_l psi2 theta2 phi2] and the linear local stiffness K_l of (5).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace pipelay {

using Vector7d = Eigen::Matrix<double, 7, 1>;

struct BeamStiffness {
  double EA = 0, EI = 0, GJ = 0;
};

struct ElementNodes {
  Eigen::Vector3d x1, x2;     // current positions
  Eigen::Quaterniond q1, q2;  // current nodal triads
};

// The element's local state: what its section forces and the checks of a converged state read.
struct CorotationalSection {
  Vector7d localDeformation;              // d_l
  Vector7d localForce;                    // K_l d_l: [Mx1 My1 Mz1 N Mx2 My2 Mz2]
  Eigen::Matrix3d frame;                  // element triad E = [e1 e2 e3]
  double length = 0;                      // current chord length L
};

struct CorotationalResponse : CorotationalSection {
  Eigen::Matrix<double, 12, 1> force;     // internal force F = B^T K_l d_l, [F1 M1 F2 M2]
  // dF w.r.t. [du1 w1 du2 w2] (w: spins), if requested; row-major like Matrix12d (module.h), as
  // which the beam module hands it to the assembly.
  Eigen::Matrix<double, 12, 12, Eigen::RowMajor> tangent;
};

// The local rotations (3) come out of the arcsine of half the triad mismatch, so they are defined
// for |angle| < 90 degrees between a nodal triad and the element frame: far beyond the small local
// rotations a reasonable mesh sees. Throws std::domain_error past that (a mesh too coarse for the
// deformation, or a diverging iterate), which the solver reports as a failed step.
CorotationalResponse evaluateCorotationalElement(const ElementNodes& nodes, double restLength,
                                                 const BeamStiffness& stiffness, bool wantTangent);

// The local state alone, without the nodal forces (which cost as much again): for results and
// checks. The same values, bit for bit, as evaluateCorotationalElement's; the same domain.
CorotationalSection evaluateCorotationalSection(const ElementNodes& nodes, double restLength,
                                                const BeamStiffness& stiffness);

}  // namespace pipelay
