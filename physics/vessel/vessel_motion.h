// Vessel rigid-body motion from displacement RAOs (formulation.md §5, de Vries (41)-(42)), and the
// motion of a point fixed on the vessel (a hang-off point). A building block for dynamics: nothing
// here reads a scene.
//
// Axes and signs. The vessel's axes: x forward (towards the bow), y to port, z up, with the origin
// at the reference point (the centre of motion the RAOs are given for). The vessel's mean heading
// psi is the angle of its x axis, counter-clockwise from global x. The six motions xi_j are surge,
// sway, heave (m, along the vessel's mean x, y, z) and roll, pitch, yaw (rad, right-handed about
// them): positive roll lowers the starboard side, positive pitch lowers the bow, positive yaw turns
// the bow to port. The relative wave heading is beta = mu - psi (mu the wave component's direction of
// travel, wave_field.h): 0 following seas (waves running from stern to bow), 90 deg waves running
// towards port (coming from starboard), 180 deg head seas.
//
// Phase convention (stated because tools differ): for wave components a_i, w_i, k_i, mu_i, eps_i
//   xi_j(t) = sum_i A_j(w_i, beta_i) a_i cos(w_i t - k_i xbar_i(x_ref(t)) + eps_i + zeta_j(w_i, beta_i))
// where A_j is the RAO amplitude (m/m, rad/m) and zeta_j the phase LEAD of motion j over the wave
// elevation at the reference point, xbar_i(p) = p_x cos mu_i + p_y sin mu_i. zeta = +90 deg: the
// motion peaks a quarter period BEFORE the crest passes the reference point. A table from a tool
// that reports phase lags needs zeta = -lag. The RAOs are looked up at the wave (absolute)
// frequency w_i; with a forward speed U the reference point moves, x_ref(t) = x0 + U t e_psi, and the
// motion oscillates at the encounter frequency w_e = w - k U cos(beta) through that phase.
//
// Hang-off point: the point at offset r (vessel axes) from the reference point is at
//   x(t) = x_ref(t) + R_psi (xi_t + R(roll, pitch, yaw) r),   xi_t = (surge, sway, heave),
// an exact rotation with R = Rz(yaw) Ry(pitch) Rx(roll): roll first, then pitch, then yaw, each about
// the vessel's mean (fixed) axes — the x-y-z sequence, equivalently the z-y'-x'' intrinsic sequence
// of seakeeping (Fossen). Velocity and acceleration are analytic: the harmonic sums are
// differentiated term by term and R's derivatives follow from the product rule with
// dRx/dq = Rx ~e_x etc. (tests/vessel_test.cpp checks them against finite differences).
//
// RAO table (RaoTable): for each frequency and relative heading the 6 amplitudes and phases; linear
// interpolation in frequency and in heading (periodic over 360 deg), the amplitude linearly and the
// phase linearly along the shorter arc (so 350 and 10 deg blend through 0, not 180). Outside the
// table's frequency range the nearest row is used (constant extrapolation); one heading means the
// same RAO for all headings.
//
// CSV format (RaoTable::readCsv). Lines whose first non-blank character is '#' and blank lines are
// skipped. The first other line names the columns (comma separated, any order, names exact):
//   period_s  or  frequency_rad/s          the wave period (s) or angular frequency (rad/s)
//   heading_deg  or  heading_rad           the relative heading beta (any value; taken modulo 360)
//   surge_amp_m/m, sway_amp_m/m, heave_amp_m/m
//   roll_amp_deg/m, pitch_amp_deg/m, yaw_amp_deg/m   (or ..._amp_rad/m)
//   <dof>_phase_deg  (or <dof>_phase_rad)  zeta_j as defined above, for each of the six
// All 14 columns are required, nothing else is allowed, and the rows must fill the grid of the
// distinct periods and headings exactly once each (in any order). For example:
//   # RAOs of the lay vessel, phase lead over the wave at the centre of motion
//   period_s,heading_deg,surge_amp_m/m,surge_phase_deg,sway_amp_m/m,sway_phase_deg,heave_amp_m/m,
//     heave_phase_deg,roll_amp_deg/m,roll_phase_deg,pitch_amp_deg/m,pitch_phase_deg,yaw_amp_deg/m,
//     yaw_phase_deg                                              (one line in the file)
//   8,180,0.2,-90,0,0,0.6,-20,0,0,0.8,70,0,0
// writeCsv writes frequency_rad/s, heading_rad and radians throughout (shortest round-trip digits),
// so that reading it back gives the same table bit for bit.
//
// Closed-form RAOs of a box-shaped hull (boxRao), for when no table is given. Estimates, not a
// seakeeping analysis:
//  - heave and pitch: Jensen, Mansour & Olsen (2004), "Estimation of ship motions using closed-form
//    expressions", Ocean Engineering 31, 61-85, with block coefficient 1 (a box, homogeneously
//    loaded). With k = w^2/g, k_e = |k cos beta|, sigma = k_e L/2, alpha = 1 - Fn sqrt(kL) cos beta =
//    w_e/w, Fn = U/sqrt(gL):
//      kappa = exp(-k_e T),  A = 2 sin(k B alpha^2 / 2) exp(-k T alpha^2),
//      f = sqrt((1 - kT)^2 + (A^2 / (k B alpha^3))^2),
//      F = kappa f sin(sigma)/sigma,   G = kappa f (6/L) (sin(sigma) - sigma cos(sigma)) / sigma^2,
//      eta = 1 / sqrt((1 - 2 k T alpha^2)^2 + (A^2 / (k B alpha^2))^2)
//    heave amplitude eta F (m/m), pitch eta G (rad/m): uncoupled single-DOF oscillators with natural
//    frequency sqrt(g / 2T) (added mass equal to the displaced mass) and the 2D radiation damping.
//    The paper gives amplitudes; the phases here are those of the same oscillators: heave lags the
//    wave at the reference point by atan2(A^2/(k B alpha^2), 1 - 2kT alpha^2), and pitch lags the
//    (negative) wave slope along the hull by the same angle, so that in long waves the box follows
//    the surface: heave -> a cos(theta), pitch -> -a k cos(beta) sin(theta). Limits: deep water;
//    the heading enters only through k_e (in beam seas kappa = 1 and nothing attenuates heave over
//    the beam); no heave-pitch coupling; alpha must stay above 0.2 (following seas faster than the
//    waves are refused).
//  - roll: a single-DOF oscillator driven by the restoring moment of the waterplane-averaged wave
//    slope (the "effective wave slope" model with no decay over the draught and no diffraction, an
//    upper estimate in short waves): static roll k sin(beta) g_L g_B, g_L = sin(k cos(beta) L/2) /
//    (k cos(beta) L/2) the average along the hull and g_B = 3 (sin s - s cos s)/s^3, s = k sin(beta)
//    B/2, the waterplane-inertia-weighted average across it; natural frequency sqrt(g GM)/r_44 with
//    GM = T/2 + B^2/(12 T) - KG (a box's KB + BM - KG) and r_44 the roll radius of gyration including
//    added inertia (default 0.4 B); damping ratio zeta_44 (default 0.1: roll damping is viscous and
//    no closed form predicts it, give a value from experience or a decay test).
//  - surge, sway, yaw: the Froude-Krylov force of the undisturbed wave on the box's faces acting on
//    its mass (rho L B T, uniform: I_zz = m (L^2 + B^2)/12) alone: no added mass, no diffraction, no
//    mooring or DP stiffness (wave-frequency motion is not resisted by either). Exact in the
//    long-wave limit, where the box moves with the water (surge -> a cos(beta) sin(theta), sway ->
//    a sin(beta) sin(theta), yaw -> -a k sin(beta) cos(beta) (L^2 - B^2)/(L^2 + B^2) cos(theta));
//    an overestimate once the wave length nears the hull's dimensions.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "waves/wave_field.h"

namespace pipelay {

using Vector6d = Eigen::Matrix<double, 6, 1>;

enum VesselDof : int { kSurge = 0, kSway = 1, kHeave = 2, kRoll = 3, kPitch = 4, kYaw = 5 };

struct RaoEntry {
  double amplitude = 0;  // m/m (surge, sway, heave) or rad/m (roll, pitch, yaw)
  double phase = 0;      // zeta, rad: the lead over the wave elevation at the reference point
};
using Rao6 = std::array<RaoEntry, 6>;

// The RAOs at angular frequency w (rad/s, > 0) and relative heading beta (rad).
using RaoFunction = std::function<Rao6(double omega, double relativeHeading)>;

class RaoTable {
 public:
  // frequencies (rad/s, > 0, distinct) and headings (rad, distinct modulo 2 pi), in any order;
  // values[h * frequencies.size() + f]. Throws std::invalid_argument on a malformed grid.
  RaoTable(std::vector<double> frequencies, std::vector<double> headings, std::vector<Rao6> values);
  // The same RAOs at every frequency and heading.
  static RaoTable constant(const Rao6& rao);

  static RaoTable readCsv(const std::string& path);
  // Throws std::runtime_error "<source>:<line>: ..." on malformed input.
  static RaoTable parseCsv(std::istream& in, const std::string& source = "RAO table");
  void writeCsv(std::ostream& out) const;

  Rao6 at(double omega, double relativeHeading) const;
  Rao6 operator()(double omega, double relativeHeading) const { return at(omega, relativeHeading); }

  const std::vector<double>& frequencies() const { return frequencies_; }  // increasing
  const std::vector<double>& headings() const { return headings_; }        // increasing, [0, 2 pi)
  const Rao6& value(int heading, int frequency) const {
    return values_[heading * frequencies_.size() + frequency];
  }

 private:
  Rao6 atHeadingIndex(int heading, double omega) const;
  std::vector<double> frequencies_, headings_;
  std::vector<Rao6> values_;
};

// A box-shaped hull for boxRao (see the header for the formulas).
struct BoxHull {
  double length = 0, beam = 0, draught = 0;  // L, B, T, m
  double kg = 0;                  // height of the centre of gravity above the keel, m
  double rollGyrationRadius = 0;  // r_44 including added inertia, m; 0: 0.4 B
  double rollDamping = 0.1;       // zeta_44, fraction of critical
  double speed = 0;               // forward speed U, m/s (enters alpha and the encounter frequency)
  double gravity = 9.81;
};

// Closed-form RAOs of the box at wave frequency w (> 0) and relative heading beta. Throws
// std::invalid_argument for a degenerate hull (non-positive dimensions, GM <= 0) and
// std::domain_error when alpha = w_e/w < 0.2.
Rao6 boxRao(const BoxHull& hull, double omega, double relativeHeading);
RaoFunction boxRaoFunction(const BoxHull& hull);

struct VesselPlacement {
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();  // reference point at t = 0, global, m
  double heading = 0;                                   // psi, rad
  double speed = 0;                                     // U along the heading, m/s
};

// Where a point fixed on the vessel is and how it moves (global axes), and the vessel's attitude:
// rotation maps vessel axes to global ones (R_psi R(roll, pitch, yaw)).
struct PointMotion {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d angularVelocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angularAcceleration = Eigen::Vector3d::Zero();
};

// The six motions and their first two time derivatives (vessel mean axes; m and rad).
struct VesselDofs {
  Vector6d value = Vector6d::Zero(), rate = Vector6d::Zero(), acceleration = Vector6d::Zero();
};

// The rotation and its first two time derivatives, for R = Rz(yaw) Ry(pitch) Rx(roll).
struct RotationJet {
  Eigen::Matrix3d r, rDot, rDDot;
};
RotationJet rotationJet(const Eigen::Vector3d& angles, const Eigen::Vector3d& rates,
                        const Eigen::Vector3d& accelerations);  // (roll, pitch, yaw) each

class VesselMotion {
 public:
  // Each wave component's response, fixed at construction (the RAOs are read once per component).
  struct ComponentResponse {
    double encounterFrequency = 0;  // w_e = w - k U cos(beta), rad/s
    double phase0 = 0;              // eps - k xbar(x0), rad
    Vector6d amplitude = Vector6d::Zero(), phase = Vector6d::Zero();  // A_j a_i (m, rad); zeta_j
  };

  explicit VesselMotion(const VesselPlacement& placement);  // still water: steady motion only
  VesselMotion(const VesselPlacement& placement, const WaveField& waves, const RaoFunction& rao);

  VesselDofs dofs(double t) const;
  // The point at offset r (vessel axes, from the reference point) at time t.
  PointMotion pointMotion(const Eigen::Vector3d& offset, double t) const;
  // The reference point's mean position x0 + U t e_psi (what the wave phase is taken at).
  Eigen::Vector3d meanReference(double t) const;

  const VesselPlacement& placement() const { return placement_; }
  const std::vector<ComponentResponse>& responses() const { return responses_; }

 private:
  VesselPlacement placement_;
  Eigen::Matrix3d headingRotation_;
  std::vector<ComponentResponse> responses_;
  // The responses as dofs() sums them, kQuad components at a time (waves/quad.h): per component i
  // its w_e and phase0, and per degree of freedom j at j * stride + i the amplitude's parts in
  // phase and in quadrature with the component's wave, A cos(zeta_j) and A sin(zeta_j), so that
  //   A cos(theta + zeta) = (A cos zeta) cos(theta) - (A sin zeta) sin(theta)
  // needs the cosine and sine of each component's theta only, not of one phase per degree of
  // freedom (a sixth of the sines and cosines). stride is the number of components padded to a
  // multiple of kQuad with zero amplitudes.
  struct DofArrays {
    std::vector<double> frequency, phase0;
    std::vector<double> inPhase, quadrature;
    int stride = 0;
  };
  DofArrays arrays_;
  double waveRamp_ = 0;  // the sea's ramp-in, s (wave_field.h)
};

}  // namespace pipelay
