// Morison hydrodynamic loads on straight pipe elements (formulation.md §4, (34)-(36)), a building
// block for dynamics: the loads, their exact derivatives, the added-mass matrix, and a current
// profile. Not a PhysicsModule yet; nothing here reads a scene.
//
// Per unit (current) length, on an element with chord axis e1 = (x2 - x1)/|x2 - x1|, at a point
// where the water moves with v_w, a_w and the pipe with v:
//   v_r  = v_w - v                        relative velocity
//   v_rn = v_r - (v_r.e1) e1              its normal part,  v_rt = (v_r.e1) e1 its axial part
//   q    = 1/2 rho C_d D |v_rn| v_rn      normal drag
//        + 1/2 rho C_t (pi D) |v_rt| v_rt tangential (skin-friction) drag, C_t on the wetted
//                                         perimeter pi D (NOT on D); C_t = 0 switches it off
//        + rho (1 + C_a) A a_wn           Froude-Krylov (rho A a_wn) plus the water-acceleration
//                                         part of the added mass (rho C_a A a_wn), A = pi D^2/4.
// This is the standard split of Morison's inertia force, rho C_m A a_wn - rho C_a A a_n with
// C_m = 1 + C_a: the first part is a load (this file's elementMorison); the second depends on the
// pipe's own acceleration a and belongs in the MASS matrix, rho C_a A (I - e1 e1^T) per metre, normal
// directions only (elementAddedMass). A pipe that moves with the water (v = v_w, a = a_w) is left
// with the Froude-Krylov force rho A a_wn alone.
//
// Element scheme (lumped, nodal sampling): q_i is evaluated at node i with node i's water
// kinematics and pipe velocity and the element's e1; with L the current chord length
//   F1 = b1 L q1,   F2 = b2 L q2,   M1 = bm1 L^2 e1 x qbar,   M2 = bm2 L^2 e1 x qbar,
//   qbar = (q1 + q2)/2,
// nodal vector [F1 M1 F2 M2]. Fully submerged: b1 = b2 = 1/2, bm1 = -bm2 = 1/12 (half the length to
// each node and the moments L^2/12 e1 x qbar of a uniform load, as distributed_load.cpp).
//
// Partial submersion (h_i = surface - z_i > 0 means wet): b1, b2, bm1, bm2 are buoyancy's factors
// of the wet fraction hbar = h_wet/(h_wet - h_dry) (formulation.md (23)-(26)): wet node
// b = hbar - hbar^2/2, dry node b = hbar^2/2. They are those of a uniform load on the wet part, and
// they are continuous at both ends: hbar -> 0 (the wet node reaches the surface: everything -> 0)
// and hbar -> 1 (the dry node reaches the surface: -> 1/2, 1/2, 1/12, -1/12). The simpler
// "wet node gets hbar L/2 q, dry node nothing" jumps by L/2 q_dry when the dry node gets wet, so it
// is not used. Both nodes dry: zero. The dry node's q enters with weight hbar^2/2, so the caller
// passes kinematics for it too (e.g. the wave field clamped at, or stretched to, the surface).
//
// Derivatives (exact, analytic: morison.cpp derives them; morison_reference.cpp, on the dual
// numbers of dual.h, is the oracle tests/morison_test.cpp compares them with): the loads depend on
// the node positions (through e1, L, the wet fraction, and the water kinematics' spatial gradients
// when given) and on the node velocities (the drag damping, including the linearisation of |v_rn|
// and |v_rt|); the nodal triads do not enter, so the rotation/spin columns of both 12x12 matrices
// are zero. |v|v is C^1 everywhere (derivative 0 at v = 0, which is what the code returns), but its
// second derivative jumps at v = 0: finite-difference checks must stay farther from v = 0 than
// their step.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "module.h"

namespace pipelay {

struct MorisonCoefficients {
  double waterDensity = 1025.0;  // rho, kg/m^3
  double diameter = 0.0;         // D: the hydrodynamic outer diameter (coating included), m
  double dragNormal = 1.0;       // C_d, on D
  double addedMass = 1.0;        // C_a (C_m = 1 + C_a), on A = pi D^2/4
  double dragTangential = 0.0;   // C_t, on pi D (skin friction); 0: none
  double area() const;           // A = pi D^2 / 4
};

// The water's motion at one point, global axes. velocity: wave particle velocity plus current.
// The gradients d(velocity)/dx and d(acceleration)/dx are optional (zero by default): when given,
// the position derivative includes the change of the kinematics as the node moves through the wave.
struct WaterKinematics {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  Eigen::Matrix3d velocityGradient = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d accelerationGradient = Eigen::Matrix3d::Zero();
};

// The Morison load per unit length (the q above) on a pipe with unit axis e1, relative velocity
// vRelative = v_w - v and water acceleration aWater. No wet-fraction logic.
Eigen::Vector3d morisonLoadPerLength(const Eigen::Vector3d& e1, const Eigen::Vector3d& vRelative,
                                     const Eigen::Vector3d& aWater, const MorisonCoefficients& c);

// The external Morison load (N, N m) on one element's nodes [F1 M1 F2 M2] (the scheme above), and
// when asked its derivatives: dFdx with respect to [du1 w1 du2 w2] (w: spins; those columns are
// zero), dFdv with respect to the nodal velocities [v1 omega1 v2 omega2] (angular-velocity columns
// zero); with neither asked for, nothing is differentiated. The sign is that of the load; a
// residual carrying -F_ext takes -F, -dFdx, -dFdv.
// x1, x2: node positions; v1, v2: node velocities; surface: z of the (instantaneous) water surface.
Vector12d elementMorison(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                         const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                         const WaterKinematics& water1, const WaterKinematics& water2,
                         const MorisonCoefficients& c, double surface, Matrix12d* dFdx,
                         Matrix12d* dFdv);

// What a residual carrying -F_ext takes from the load: returns -F (elementMorison's F) and, when K
// is given, K = -(dFdx + velocityFactor dFdv), velocityFactor the time integrator's
// d(velocity)/d(position). One matrix instead of two: what the hydrodynamics module assembles.
Vector12d elementMorisonResidual(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                 const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                                 const WaterKinematics& water1, const WaterKinematics& water2,
                                 const MorisonCoefficients& c, double surface,
                                 double velocityFactor, Matrix12d* K);

// elementMorisonResidual for up to kMorisonLanes elements at once (count of them, 1 to 8), one per
// AVX-512 lane (lanes.h): residual[i] and, when K is given, K[i] for elements[i], the same to
// round-off (the compiler may fuse a multiply and an add in one and not the other), about three
// times faster per element (tools/benchmarks/element_benchmark.cpp).
struct MorisonElement {
  Eigen::Vector3d x1, x2, v1, v2;
  const WaterKinematics* water1 = nullptr;
  const WaterKinematics* water2 = nullptr;
  MorisonCoefficients coefficients;
  double surface = 0;
};
constexpr int kMorisonLanes = 8;
void elementMorisonResiduals(int count, const MorisonElement* elements, double velocityFactor,
                             Vector12d* residual, Matrix12d* K);

// The element's lumped added-mass matrix (kg), acting on the nodal accelerations [a1 alpha1 a2
// alpha2]: rho C_a A L b_i (I - e1 e1^T) on node i's translational block (b_i the submersion factors
// above: 1/2 each when fully wet), zero elsewhere. Rotational added inertia (and the moments of the
// consistent distribution) is neglected. Its dependence on the positions (through e1, L, b_i) is
// not differentiated here.
Matrix12d elementAddedMass(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                           const MorisonCoefficients& c, double surface);
// Its only nonzero blocks: node 1's and node 2's translational ones.
struct AddedMassBlocks {
  Eigen::Matrix3d node1, node2;
};
AddedMassBlocks elementAddedMassBlocks(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                       const MorisonCoefficients& c, double surface);

// elementMorisonResiduals left in lanes, element i in lane i (what the hydrodynamics module hands
// to ContributionSink::addPairs without unpacking it), and when addedMass is given each element's
// elementAddedMassBlocks into addedMass[i] (to round-off).
void elementMorisonResiduals(int count, const MorisonElement* elements, double velocityFactor,
                             Vector12Lanes& residual, Matrix12Lanes* K,
                             AddedMassBlocks* addedMass = nullptr);

// A current profile: horizontal speed and direction against depth below the surface, linearly
// interpolated between the given points (speed and direction separately; direction in radians
// from +x towards +y, the way the water flows, interpolated as given, without wrapping), constant
// beyond the first and last points; one point means a uniform current; none means no current. The
// current adds to the wave particle velocity.
class CurrentProfile {
 public:
  struct Point {
    double depth;      // m below the surface, >= 0
    double speed;      // m/s
    double direction;  // rad
  };
  CurrentProfile() = default;
  // Points in increasing depth (strictly); throws std::invalid_argument otherwise.
  explicit CurrentProfile(std::vector<Point> points);
  static CurrentProfile uniform(double speed, double direction);

  Eigen::Vector3d velocityAtDepth(double depth) const;
  // At height z with the surface at surfaceLevel (depth = surfaceLevel - z).
  Eigen::Vector3d velocityAt(double z, double surfaceLevel) const;
  // d(velocity)/dx at height z (only the z column is nonzero), for WaterKinematics.velocityGradient.
  // At a profile point the slope of the segment below it is used.
  Eigen::Matrix3d velocityGradientAt(double z, double surfaceLevel) const;
  bool empty() const { return points_.empty(); }

 private:
  std::vector<Point> points_;
};

}  // namespace pipelay
