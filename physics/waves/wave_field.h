// Waves: a sea state as a sum of linear (Airy) components, its surface elevation and its water
// particle kinematics (formulation.md §5, de Vries (37)-(40)). A building block for dynamics: nothing
// here reads a scene.
//
// Component i: amplitude a_i (m), angular frequency w_i (rad/s), wave number k_i (rad/m), direction
// mu_i (rad, counter-clockwise from global +x, the direction the wave TRAVELS), phase eps_i (rad):
//   theta_i = w_i t - k_i xbar_i + eps_i,   xbar_i = x cos(mu_i) + y sin(mu_i)      (38)
//   eta     = sum_i a_i cos(theta_i)                                                 (37), (40)
// the paper's sign convention: a crest is at xbar = 0 at t = 0 when eps = 0, and moves towards +xbar.
//
// Kinematics from the potential Phi_i = -(a_i g / w_i) cosh(k(z+d))/cosh(kd) sin(theta_i) ((39) for
// d -> infinity), z measured from the still-water level (z < 0 below it), d the water depth:
//   horizontal velocity  u = a w C(z) cos(theta) (cos mu, sin mu),  w = -a w S(z) sin(theta)
//   acceleration (du/dt) = -a w^2 C(z) sin(theta) (cos mu, sin mu),  -a w^2 S(z) cos(theta)
//   finite depth: C = cosh(k(z+d))/sinh(kd), S = sinh(k(z+d))/sinh(kd), w^2 = g k tanh(kd)
//   deep water:   C = S = e^{kz},                                       w^2 = g k
// (g k / w = w / tanh(kd) folds the potential's prefactor into these.) The accelerations are the
// local ones, du/dt at a fixed point: the convective part (u.grad)u is second order in the wave
// amplitude and is dropped, as linear theory and Morison's equation (formulation.md §4) expect. The
// finite-depth profiles are evaluated as (e^{kz} +- e^{-k(z+2d)}) / (1 - e^{-2kd}), the same
// quantities without overflow for large kd, so they approach the deep-water ones smoothly.
//
// Choices where linear theory says nothing:
//  - Above the still-water level but below the instantaneous surface (0 < z <= eta) the kinematics
//    are those at z = 0 ("constant stretching", vertical extrapolation with zero slope): linear
//    theory is only defined up to z = 0 and e^{kz} grows without bound above it. Wheeler stretching
//    is the common alternative; it is not implemented.
//  - Above the instantaneous surface (z > eta): zero (air).
//  - Below the seabed (z < -d, a pipe pressed into the soil by the penalty contact): the values at
//    z = -d, where the vertical velocity is zero.
// Each component's k must solve the dispersion relation for the field's depth (waveNumber() below;
// the builders do that), or the potential does not satisfy the free-surface condition.
//
// Irregular seas (40): a spectrum S(w) cut into N bands of equal width dw over [w_min, w_max], one
// component per band with amplitude sqrt(2 S(w_i) dw) at w_i either at a random point inside its
// band (default: a sum of equally spaced frequencies repeats itself every 2 pi / dw, which for
// N = 200 over 0.3-3 rad/s is only ~470 s) or at the band centre. Phases and frequency offsets come
// from SplitMix64 (splitmix64.h) seeded by the user, so the sea is the same on every machine. Per
// component, in order: the phase eps_i = 2 pi u, then (random frequencies only) the offset
// w_i = w_min + (i + u') dw (u' drawn and discarded for band centres, so switching the option keeps
// the phases).
//
// Spectra (m^2 s / rad, one-sided, over w in rad/s):
//  - Pierson-Moskowitz in terms of Hs and Tz, as the paper writes it:
//      S(w) = 4 pi^3 Hs^2 / (w^5 Tz^4) exp(-16 pi^3 / (w^4 Tz^4)).
//    Its moments are m0 = Hs^2/16 and 2 pi sqrt(m0/m2) = Tz exactly over (0, inf); its peak is at
//    w_p = (2 pi / Tz) (4 / (5 pi))^{1/4}, i.e. Tp = 1.408 Tz.
//  - JONSWAP (Hs, Tp, gamma): S = C(gamma) S_PM(w; w_p) gamma^r, r = exp(-(w - w_p)^2 / (2 s^2 w_p^2)),
//    s = 0.07 for w <= w_p and 0.09 above, with S_PM(w; w_p) = (5/16) Hs^2 w_p^4 w^-5
//    exp(-5/4 (w_p/w)^4) (the same Pierson-Moskowitz shape written with its peak). C(gamma) makes the
//    variance exactly Hs^2/16 over (0, inf): C = m0_PM / (m0_PM + dm), with m0_PM = Hs^2/16 (closed
//    form) and dm = int S_PM (gamma^r - 1) dw computed once by composite Simpson (4000 intervals) over
//    w_p [1 - 12 * 0.07, 1 + 12 * 0.09], outside which gamma^r - 1 < gamma e^-72. (DNV-RP-C205's
//    1 - 0.287 ln(gamma) is the usual approximation of the same C.) gamma = 1 gives Pierson-Moskowitz.
//  The discrete sea loses the variance outside [w_min, w_max]; the default range, 0.5 w_p to 5 w_p,
//  keeps 99.8 % of a Pierson-Moskowitz spectrum's variance (m0 lost beyond b: 1 - e^{-5/4 (w_p/b)^4})
//  but only 95 % of its m2, whose tail decays like w^-3, so Tz measured from the discrete sea comes
//  out 2.5 % long. Nothing is rescaled to make up for the truncation.
//
// Checkpoints: a sea is its components (plus the water column); packComponents/unpackComponents turn
// them into a flat array of 5 doubles per component and back, bit for bit.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <vector>

namespace pipelay {

// The water the waves run in. depth = infinity: deep water (e^{kz} profiles, k = w^2/g).
struct WaterColumn {
  double gravity = 9.81;                                     // m/s^2
  double depth = std::numeric_limits<double>::infinity();   // m, > 0
  double surfaceLevel = 0.0;                                 // z of the still-water level, m
  bool deep() const { return depth == std::numeric_limits<double>::infinity(); }
};

struct WaveComponent {
  double amplitude = 0;   // a_i, m
  double frequency = 0;   // w_i, rad/s
  double waveNumber = 0;  // k_i, rad/m
  double direction = 0;   // mu_i, rad, the direction of travel
  double phase = 0;       // eps_i, rad
};

// The wave number of angular frequency omega: w^2 = g k tanh(k d) solved by Newton's method on
// x tanh x = w^2 d / g (x = k d) from Eckart's approximation, to a relative 1e-15; w^2/g in deep
// water (depth = infinity). Throws std::invalid_argument for omega < 0 or depth <= 0.
double waveNumber(double omega, double gravity, double depth);

// A component with k from the dispersion relation of the water column.
WaveComponent makeComponent(double amplitude, double omega, double direction, double phase,
                            const WaterColumn& water);

// Flat arrays for checkpoints: [a, w, k, mu, eps] per component, in this order.
constexpr int kWaveComponentFields = 5;
std::vector<double> packComponents(const std::vector<WaveComponent>& components);
// Throws std::invalid_argument when the size is not a multiple of kWaveComponentFields.
std::vector<WaveComponent> unpackComponents(const std::vector<double>& packed);

// The water's motion at one point (global axes): velocity, local acceleration and, when asked, their
// spatial gradients G_ij = d(.)_i / dx_j (the layout of Morison's WaterKinematics).
struct WaveKinematics {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  Eigen::Matrix3d velocityGradient = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d accelerationGradient = Eigen::Matrix3d::Zero();
};

// The instantaneous surface at a horizontal position: its height (global z) and slope d(height)/dx,
// d(height)/dy.
struct SurfacePoint {
  double height = 0;
  Eigen::Vector2d slope = Eigen::Vector2d::Zero();
};

class WaveSpectrum {
 public:
  // The paper's Pierson-Moskowitz spectrum: significant wave height hs (m), mean zero-up-crossing
  // period tz (s).
  static WaveSpectrum piersonMoskowitz(double hs, double tz);
  // JONSWAP: hs (m), peak period tp (s), peak enhancement gamma (>= 1; 3.3 is the mean of the
  // JONSWAP data), normalised to variance hs^2/16 (see above).
  static WaveSpectrum jonswap(double hs, double tp, double gamma = 3.3);

  double density(double omega) const;  // S(w), m^2 s / rad; 0 for w <= 0
  double peakFrequency() const { return peak_; }
  double significantHeight() const { return hs_; }
  double normalisation() const { return normalisation_; }  // C(gamma); 1 for Pierson-Moskowitz

 private:
  WaveSpectrum() = default;
  double hs_ = 0, peak_ = 0, gamma_ = 1, normalisation_ = 1;
  double tz_ = 0;  // > 0: Pierson-Moskowitz, evaluated in the paper's form
};

struct SpectrumDiscretisation {
  int components = 200;
  double omegaMin = 0, omegaMax = 0;  // rad/s; both 0: 0.5 and 5 times the spectrum's peak
  bool randomFrequencies = true;      // false: band centres
  std::uint64_t seed = 1;
};

// The components of an irregular, long-crested sea travelling in `direction` (rad).
std::vector<WaveComponent> discretiseSpectrum(const WaveSpectrum& spectrum,
                                              const SpectrumDiscretisation& options,
                                              double direction, const WaterColumn& water);

// The sea's ramp-in factor r(t) = (1 - cos(pi t / T)) / 2 for 0 <= t < T (0 before, 1 after; T = 0:
// always 1), with r' and r''.
struct RampFactor {
  double value = 1, rate = 0, acceleration = 0;
};
RampFactor seaRamp(double duration, double t);

class WaveField {
 public:
  WaveField() = default;  // still water, deep, surface at z = 0
  WaveField(const WaterColumn& water, std::vector<WaveComponent> components);

  // A regular wave of height H (crest to trough), period T, direction mu, phase eps.
  static WaveField regular(const WaterColumn& water, double height, double period, double direction,
                           double phase = 0);
  static WaveField irregular(const WaterColumn& water, const WaveSpectrum& spectrum,
                             const SpectrumDiscretisation& options, double direction);

  // eta: the surface's height above the still-water level at (x, y), time t.
  double elevation(double x, double y, double t) const;
  // z of the instantaneous surface: surfaceLevel + eta.
  double surfaceHeight(double x, double y, double t) const;
  // The surface's height and slope at (x, y), time t.
  SurfacePoint surface(double x, double y, double t) const;
  // Velocity and local acceleration at a global point (z global: the still-water level is
  // water().surfaceLevel); gradients only when asked.
  WaveKinematics kinematics(const Eigen::Vector3d& point, double t, bool gradients = false) const;
  // The water's motion (with gradients) just below the surface when the point is above it (its z
  // brought to the surface; hydrodynamics' choice for nodes in air), and the surface over the
  // point, in one pass over the components.
  WaveKinematics kinematicsBelowSurface(const Eigen::Vector3d& point, double t,
                                        SurfacePoint& surface) const;
  Eigen::Vector3d velocity(const Eigen::Vector3d& point, double t) const;
  Eigen::Vector3d acceleration(const Eigen::Vector3d& point, double t) const;

  // Ramps the sea in over `seconds` from t = 0 with r(t) = (1 - cos(pi t / T)) / 2 (smooth; 1 after
  // T): a dynamic analysis that starts from a static state then starts without a shock. Elevation,
  // velocity and gradients scale by r; accelerations by r plus r' times the velocity.
  void setRamp(double seconds) { ramp_ = seconds; }
  double ramp() const { return ramp_; }

  // How the modules that read the sea evaluate it within a time step: true (the default), once
  // per step at the step's start configuration, then to first order in each point's motion
  // during the step (a Taylor expansion with the gradients: the error is of order (k dx)^2, k the
  // wave number, dx the motion within one step: 1e-4 for the paper's J-lay); false, at every
  // Newton iterate (every component at every point: with 100 components, several times the cost
  // of a Morison element).
  void setLinearisedPerStep(bool perStep) { linearisedPerStep_ = perStep; }
  bool linearisedPerStep() const { return linearisedPerStep_; }

  const WaterColumn& water() const { return water_; }
  const std::vector<WaveComponent>& components() const { return components_; }
  bool calm() const { return components_.empty(); }

 private:
  // The sums over the components are the cost of every evaluation (one per node and element per
  // time step), so the field keeps what they need per component as contiguous arrays of
  // constants, and the sums run kQuad components at a time (waves/quad.h: four with AVX2, eight
  // with AVX-512, where the processor has them). Components travelling the same way sit next to
  // each other, in runs: a run's heading (cos mu, sin mu) factors out of its sums, which leaves
  // eight of them for the kinematics instead of 18 and two for the surface instead of three (a
  // long-crested sea is one run).
  // Each run is padded to a multiple of kQuad with zero-amplitude copies of its last component,
  // which add exact zeros to every sum and spare the loops a remainder.
  struct Run {
    int begin = 0, end = 0;  // [begin, end) in the arrays below
    double cosMu = 1, sinMu = 0;
  };
  struct ComponentArrays {
    std::vector<double> omega, k, eps;       // the phase theta = w t - k xbar + eps
    std::vector<double> a, ak;               // surface height and slope
    std::vector<double> aw, aw2, awk, aw2k;  // velocity, acceleration and their gradients
    // finite depth: 1 / (1 - e^{-2kd}) (see depthProfiles: a product per component and point
    // instead of a quotient)
    std::vector<double> inverseDepthScale;
    // c's constants with the given amplitude: c's own, or 0 for a run's padding.
    void append(const WaveComponent& c, double amplitude, const WaterColumn& water);
    int size() const { return static_cast<int>(omega.size()); }
  };
  // Per-component values at one point and time, in the arrays' order: the phases with their cos
  // and sin, the exponents of the depth profiles and the profiles C(z), S(z).
  struct Scratch {
    std::vector<double> theta, cos, sin, exponent, c, s;
  };
  // One Scratch per thread, sized for this field: no allocation per evaluation, and const
  // evaluations stay safe to run in parallel.
  Scratch& scratch() const;
  void phases(double x, double y, double t, Scratch& w) const;
  SurfacePoint surfaceFrom(const Scratch& w, double t) const;
  // Fills w.c and w.s with C(z) and S(z); in deep water C = S and only w.c is written.
  void depthProfiles(double z, Scratch& w) const;
  WaveKinematics kinematicsFrom(double z, Scratch& w, double t, bool gradients) const;

  WaterColumn water_;
  std::vector<WaveComponent> components_;  // as given (checkpoints, vessel RAOs)
  std::vector<Run> runs_;
  ComponentArrays arrays_;
  double ramp_ = 0;  // s; 0: no ramp
  bool linearisedPerStep_ = true;
};

}  // namespace pipelay
