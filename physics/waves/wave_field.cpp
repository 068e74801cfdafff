#include "waves/wave_field.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "waves/exponential.h"
#include "waves/quad.h"
#include "waves/sine_cosine.h"
#include "waves/splitmix64.h"

namespace pipelay {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Composite Simpson's rule with n (even) intervals.
template <class F>
double simpson(const F& f, double a, double b, int n) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return sum * h / 3;
}

// The Pierson-Moskowitz shape written with its peak frequency: variance hs^2/16.
double piersonMoskowitzFromPeak(double omega, double hs, double peak) {
  const double ratio4 = std::pow(peak / omega, 4);
  return 5.0 / 16.0 * hs * hs * ratio4 / omega * std::exp(-1.25 * ratio4);
}

double jonswapSigma(double omega, double peak) { return omega <= peak ? 0.07 : 0.09; }

double peakEnhancement(double omega, double peak, double gamma) {
  const double sigma = jonswapSigma(omega, peak);
  const double d = (omega - peak) / (sigma * peak);
  return std::pow(gamma, std::exp(-0.5 * d * d));
}

}  // namespace

double waveNumber(double omega, double gravity, double depth) {
  if (!(omega >= 0)) throw std::invalid_argument("waves: negative wave frequency");
  if (!(depth > 0)) throw std::invalid_argument("waves: water depth must be positive");
  const double deepK = omega * omega / gravity;
  if (depth == std::numeric_limits<double>::infinity() || omega == 0) return deepK;
  // x tanh x = y with x = k d. Eckart's x0 = y / sqrt(tanh y) is within 5 % everywhere, from where
  // Newton converges in a handful of steps; the step is kept from more than halving x, which a
  // convergent iteration never asks for.
  const double y = deepK * depth;
  double x = y / std::sqrt(std::tanh(y));
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double t = std::tanh(x);
    const double step = (x * t - y) / (t + x * (1 - t * t));
    const double next = std::max(x - step, 0.5 * x);
    const bool done = std::abs(next - x) <= 1e-15 * x;
    x = next;
    if (done) break;
  }
  return x / depth;
}

WaveComponent makeComponent(double amplitude, double omega, double direction, double phase,
                            const WaterColumn& water) {
  return {amplitude, omega, waveNumber(omega, water.gravity, water.depth), direction, phase};
}

std::vector<double> packComponents(const std::vector<WaveComponent>& components) {
  std::vector<double> packed;
  packed.reserve(components.size() * kWaveComponentFields);
  for (const WaveComponent& c : components) {
    packed.insert(packed.end(), {c.amplitude, c.frequency, c.waveNumber, c.direction, c.phase});
  }
  return packed;
}

std::vector<WaveComponent> unpackComponents(const std::vector<double>& packed) {
  if (packed.size() % kWaveComponentFields != 0) {
    throw std::invalid_argument("waves: a packed sea has 5 numbers per component");
  }
  std::vector<WaveComponent> components;
  for (std::size_t i = 0; i < packed.size(); i += kWaveComponentFields) {
    components.push_back({packed[i], packed[i + 1], packed[i + 2], packed[i + 3], packed[i + 4]});
  }
  return components;
}

// --- spectra -------------------------------------------------------------------------------------

WaveSpectrum WaveSpectrum::piersonMoskowitz(double hs, double tz) {
  if (!(hs >= 0) || !(tz > 0)) throw std::invalid_argument("Pierson-Moskowitz: need Hs >= 0, Tz > 0");
  WaveSpectrum s;
  s.hs_ = hs;
  s.tz_ = tz;
  s.peak_ = 2 * kPi / tz * std::pow(4 / (5 * kPi), 0.25);
  return s;
}

WaveSpectrum WaveSpectrum::jonswap(double hs, double tp, double gamma) {
  if (!(hs >= 0) || !(tp > 0) || !(gamma >= 1)) {
    throw std::invalid_argument("JONSWAP: need Hs >= 0, Tp > 0, gamma >= 1");
  }
  WaveSpectrum s;
  s.hs_ = hs;
  s.peak_ = 2 * kPi / tp;
  s.gamma_ = gamma;
  // C(gamma) = m0_PM / (m0_PM + dm), dm = int S_PM (gamma^r - 1): the enhancement is negligible
  // (< gamma e^-72) beyond 12 sigma on either side, and each side is smooth for Simpson's rule.
  // Hs = 1 here: C does not depend on Hs.
  const double wp = s.peak_;
  const auto excess = [wp, gamma](double w) {
    return piersonMoskowitzFromPeak(w, 1.0, wp) * (peakEnhancement(w, wp, gamma) - 1);
  };
  const double dm = simpson(excess, wp * (1 - 12 * 0.07), wp, 2000) +
                    simpson(excess, wp, wp * (1 + 12 * 0.09), 2000);
  s.normalisation_ = (1.0 / 16.0) / (1.0 / 16.0 + dm);
  return s;
}

double WaveSpectrum::density(double omega) const {
  if (!(omega > 0)) return 0;
  if (tz_ > 0) {  // Pierson-Moskowitz exactly as the paper writes it
    const double w4t4 = std::pow(omega * tz_, 4);
    return 4 * kPi * kPi * kPi * hs_ * hs_ / (omega * w4t4) * std::exp(-16 * kPi * kPi * kPi / w4t4);
  }
  return normalisation_ * piersonMoskowitzFromPeak(omega, hs_, peak_) *
         peakEnhancement(omega, peak_, gamma_);
}

std::vector<WaveComponent> discretiseSpectrum(const WaveSpectrum& spectrum,
                                              const SpectrumDiscretisation& options,
                                              double direction, const WaterColumn& water) {
  double lo = options.omegaMin, hi = options.omegaMax;
  if (lo == 0 && hi == 0) {
    lo = 0.5 * spectrum.peakFrequency();
    hi = 5.0 * spectrum.peakFrequency();
  }
  if (options.components < 1) throw std::invalid_argument("waves: need at least one component");
  if (!(lo > 0) || !(hi > lo)) {
    throw std::invalid_argument("waves: need 0 < omega_min < omega_max");
  }
  const double dw = (hi - lo) / options.components;
  SplitMix64 random(options.seed);
  std::vector<WaveComponent> components;
  components.reserve(options.components);
  for (int i = 0; i < options.components; ++i) {
    // Draw order fixed (see the header): phase first, then the offset inside the band, drawn even
    // when it is not used so that the phases do not depend on the frequency option.
    const double phase = 2 * kPi * random.uniform();
    const double draw = random.uniform();
    const double offset = options.randomFrequencies ? draw : 0.5;
    // A random offset of exactly 0 at i = 0 would put a component at w = lo; still > 0.
    const double omega = lo + (i + offset) * dw;
    const double amplitude = std::sqrt(2 * spectrum.density(omega) * dw);
    components.push_back(makeComponent(amplitude, omega, direction, phase, water));
  }
  return components;
}

// --- the field -----------------------------------------------------------------------------------

void WaveField::ComponentArrays::append(const WaveComponent& c, double amplitude,
                                        const WaterColumn& water) {
  omega.push_back(c.frequency);
  k.push_back(c.waveNumber);
  eps.push_back(c.phase);
  a.push_back(amplitude);
  ak.push_back(amplitude * c.waveNumber);
  const double w = amplitude * c.frequency;
  aw.push_back(w);
  aw2.push_back(w * c.frequency);
  awk.push_back(w * c.waveNumber);
  aw2k.push_back(w * c.frequency * c.waveNumber);
  // -expm1 keeps the denominator accurate for small kd (shallow water).
  inverseDepthScale.push_back(water.deep() ? 1.0 : -1.0 / std::expm1(-2 * c.waveNumber * water.depth));
}

WaveField::WaveField(const WaterColumn& water, std::vector<WaveComponent> components)
    : water_(water), components_(std::move(components)) {
  if (!(water_.depth > 0)) throw std::invalid_argument("waves: water depth must be positive");
  for (const WaveComponent& c : components_) {
    if (!(c.frequency > 0) || !(c.waveNumber > 0)) {
      throw std::invalid_argument("waves: every component needs a positive frequency and wave number");
    }
    if (!std::isfinite(c.direction))
      throw std::invalid_argument("waves: every component needs a finite direction");
  }
  // Runs of equal direction (see the header), each in the given order.
  std::vector<int> order(components_.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [this](int i, int j) {
    return components_[i].direction < components_[j].direction;
  });
  for (std::size_t first = 0, next = 0; first < order.size(); first = next) {
    const double direction = components_[order[first]].direction;
    Run run{arrays_.size(), 0, std::cos(direction), std::sin(direction)};
    for (next = first; next < order.size(); ++next) {
      const WaveComponent& c = components_[order[next]];
      if (c.direction != direction) break;
      arrays_.append(c, c.amplitude, water_);
    }
    while ((arrays_.size() - run.begin) % kQuad)  // padding
      arrays_.append(components_[order[next - 1]], 0.0, water_);
    run.end = arrays_.size();
    runs_.push_back(run);
  }
}

WaveField WaveField::regular(const WaterColumn& water, double height, double period,
                             double direction, double phase) {
  if (!(period > 0)) throw std::invalid_argument("waves: a regular wave needs a positive period");
  return WaveField(water, {makeComponent(0.5 * height, 2 * kPi / period, direction, phase, water)});
}

WaveField WaveField::irregular(const WaterColumn& water, const WaveSpectrum& spectrum,
                               const SpectrumDiscretisation& options, double direction) {
  return WaveField(water, discretiseSpectrum(spectrum, options, direction, water));
}

RampFactor seaRamp(double duration, double t) {
  if (!(duration > 0) || t >= duration) return {};
  if (t <= 0) return {0, 0, 0};
  const double w = 3.14159265358979323846 / duration;
  return {0.5 * (1 - std::cos(w * t)), 0.5 * w * std::sin(w * t), 0.5 * w * w * std::cos(w * t)};
}

WaveField::Scratch& WaveField::scratch() const {
  thread_local Scratch w;
  const std::size_t n = arrays_.size();
  if (w.theta.size() == n) return w;  // sized for this field already (one field per scene)
  for (std::vector<double>* v : {&w.theta, &w.cos, &w.sin, &w.exponent, &w.c, &w.s}) v->resize(n);
  return w;
}

PIPELAY_SEA_KERNEL void WaveField::phases(double x, double y, double t, Scratch& w) const {
  for (const Run& run : runs_) {
    const double xbar = x * run.cosMu + y * run.sinMu;
    for (int i = run.begin; i < run.end; ++i)
      w.theta[i] = arrays_.omega[i] * t - arrays_.k[i] * xbar + arrays_.eps[i];
  }
  sineCosine(w.theta.data(), arrays_.size(), w.cos.data(), w.sin.data());
}

PIPELAY_SEA_KERNEL SurfacePoint WaveField::surfaceFrom(const Scratch& w, double t) const {
  SurfacePoint out;
  for (const Run& run : runs_) {
    Quad height{}, slope{};
    for (int i = run.begin; i < run.end; i += kQuad) {
      height += quadAt(arrays_.a.data(), i) * quadAt(w.cos.data(), i);
      // d(theta)/dx = -k cos(mu), so d(a cos theta)/dx = a k cos(mu) sin(theta).
      slope += quadAt(arrays_.ak.data(), i) * quadAt(w.sin.data(), i);
    }
    out.height += total(height);
    out.slope += total(slope) * Eigen::Vector2d(run.cosMu, run.sinMu);
  }
  const double r = seaRamp(ramp_, t).value;
  out.height = water_.surfaceLevel + r * out.height;
  out.slope *= r;
  return out;
}

double WaveField::elevation(double x, double y, double t) const {
  Scratch& w = scratch();
  phases(x, y, t, w);
  return surfaceFrom(w, t).height - water_.surfaceLevel;
}

double WaveField::surfaceHeight(double x, double y, double t) const {
  return water_.surfaceLevel + elevation(x, y, t);
}

SurfacePoint WaveField::surface(double x, double y, double t) const {
  Scratch& w = scratch();
  phases(x, y, t, w);
  return surfaceFrom(w, t);
}

WaveKinematics WaveField::kinematics(const Eigen::Vector3d& point, double t, bool gradients) const {
  if (components_.empty()) return {};
  Scratch& w = scratch();
  phases(point.x(), point.y(), t, w);
  // Air above the instantaneous surface (see the header).
  if (point.z() > water_.surfaceLevel && point.z() > surfaceFrom(w, t).height) return {};
  return kinematicsFrom(point.z(), w, t, gradients);
}

WaveKinematics WaveField::kinematicsBelowSurface(const Eigen::Vector3d& point, double t,
                                                 SurfacePoint& surface) const {
  Scratch& w = scratch();
  phases(point.x(), point.y(), t, w);
  surface = surfaceFrom(w, t);
  if (components_.empty()) return {};
  return kinematicsFrom(std::min(point.z(), surface.height - 1e-9), w, t, true);
}

PIPELAY_SEA_KERNEL void WaveField::depthProfiles(double z, Scratch& w) const {
  const int n = arrays_.size();
  for (int i = 0; i < n; ++i) w.exponent[i] = arrays_.k[i] * z;
  exponential(w.exponent.data(), n, w.c.data());
  if (water_.deep()) return;
  // cosh(k(z+d))/sinh(kd) = (e^{kz} + e^{-k(z+2d)}) / (1 - e^{-2kd}): decaying exponentials
  // only, no overflow for large kd (see the header).
  for (int i = 0; i < n; ++i) w.exponent[i] = -arrays_.k[i] * (z + 2 * water_.depth);
  exponential(w.exponent.data(), n, w.s.data());
  for (int i = 0; i < n; ++i) {
    const double e1 = w.c[i], e2 = w.s[i];
    w.c[i] = (e1 + e2) * arrays_.inverseDepthScale[i];
    w.s[i] = (e1 - e2) * arrays_.inverseDepthScale[i];
  }
}

PIPELAY_SEA_KERNEL WaveKinematics WaveField::kinematicsFrom(double height, Scratch& w, double t,
                                         bool gradients) const {
  WaveKinematics out;
  double z = height - water_.surfaceLevel;
  // Constant stretching between the still-water level and the surface; the seabed's value below
  // the seabed (see the header).
  bool clamped = false;
  if (z > 0) {
    z = 0;
    clamped = true;
  } else if (!water_.deep() && z < -water_.depth) {
    z = -water_.depth;
    clamped = true;
  }
  const double zSlope = clamped ? 0.0 : 1.0;  // the profiles do not change with z where clamped
  depthProfiles(z, w);
  const double* profileS = water_.deep() ? w.c.data() : w.s.data();
  // Sums over the components, as scalars (per component, d = (cos mu, sin mu, 0) the heading):
  //   velocity     u_h = sum aw C cos(theta) d,         u_z = -sum aw S sin(theta)
  //   acceleration a_h = -sum aw^2 C sin(theta) d,     a_z = -sum aw^2 S cos(theta)
  // and the gradients, from d(theta)/dx_j = -k d_j horizontally, dC/dz = k S, dS/dz = k C:
  //   G = sum P d d^T + Q (z d^T + zSlope d z^T) - zSlope (sum P) z z^T,
  // P = aw k C sin(theta), Q = aw k S cos(theta) for the velocity (aw^2 k C cos(theta) and
  // -aw^2 k S sin(theta) for the acceleration). Within a run d is one vector, so each run sums the
  // eight scalar factors (U, W, A, B, and P and Q of both) and multiplies by its heading after.
  double ux = 0, uy = 0, uz = 0, ax = 0, ay = 0, az = 0;
  double pu[3] = {0, 0, 0}, qu[2] = {0, 0}, pa[3] = {0, 0, 0}, qa[2] = {0, 0};  // xx xy yy, x y
  double puSum = 0, paSum = 0;
  for (const Run& run : runs_) {
    Quad U{}, W{}, A{}, B{}, Pu{}, Qu{}, Pa{}, Qa{};
    for (int i = run.begin; i < run.end; i += kQuad) {
      const Quad c = quadAt(w.c.data(), i), s = quadAt(profileS, i);
      const Quad cosTheta = quadAt(w.cos.data(), i), sinTheta = quadAt(w.sin.data(), i);
      const Quad cCos = c * cosTheta, cSin = c * sinTheta, sCos = s * cosTheta, sSin = s * sinTheta;
      const Quad aw = quadAt(arrays_.aw.data(), i), aw2 = quadAt(arrays_.aw2.data(), i);
      const Quad awk = quadAt(arrays_.awk.data(), i), aw2k = quadAt(arrays_.aw2k.data(), i);
      U += aw * cCos;
      W += aw * sSin;
      A += aw2 * cSin;
      B += aw2 * sCos;
      Pu += awk * cSin;
      Qu += awk * sCos;
      Pa += aw2k * cCos;
      Qa -= aw2k * sSin;
    }
    const double dx = run.cosMu, dy = run.sinMu;
    ux += total(U) * dx;
    uy += total(U) * dy;
    uz -= total(W);
    ax -= total(A) * dx;
    ay -= total(A) * dy;
    az -= total(B);
    pu[0] += total(Pu) * dx * dx;
    pu[1] += total(Pu) * dx * dy;
    pu[2] += total(Pu) * dy * dy;
    puSum += total(Pu);
    qu[0] += total(Qu) * dx;
    qu[1] += total(Qu) * dy;
    pa[0] += total(Pa) * dx * dx;
    pa[1] += total(Pa) * dx * dy;
    pa[2] += total(Pa) * dy * dy;
    paSum += total(Pa);
    qa[0] += total(Qa) * dx;
    qa[1] += total(Qa) * dy;
  }
  out.velocity = {ux, uy, uz};
  out.acceleration = {ax, ay, az};
  if (gradients) {
    const auto gradient = [zSlope](const double* P, double pSum, const double* Q) {
      Eigen::Matrix3d G;
      G << P[0], P[1], zSlope * Q[0],
           P[1], P[2], zSlope * Q[1],
           Q[0], Q[1], -zSlope * pSum;
      return G;
    };
    out.velocityGradient = gradient(pu, puSum, qu);
    out.accelerationGradient = gradient(pa, paSum, qa);
  }
  const RampFactor r = seaRamp(ramp_, t);
  if (r.value != 1) {  // d/dt (r v) = r a + r' v
    out.acceleration = r.value * out.acceleration + r.rate * out.velocity;
    out.velocity *= r.value;
    out.accelerationGradient = r.value * out.accelerationGradient + r.rate * out.velocityGradient;
    out.velocityGradient *= r.value;
  }
  return out;
}

Eigen::Vector3d WaveField::velocity(const Eigen::Vector3d& point, double t) const {
  return kinematics(point, t).velocity;
}

Eigen::Vector3d WaveField::acceleration(const Eigen::Vector3d& point, double t) const {
  return kinematics(point, t).acceleration;
}

}  // namespace pipelay
