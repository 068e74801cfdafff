#include "vessel/vessel_motion.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "waves/quad.h"
#include "waves/sine_cosine.h"

namespace pipelay {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;
constexpr const char* kDofNames[6] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};

// An angle brought into (-pi, pi].
double wrapPhase(double a) {
  a = std::remainder(a, kTwoPi);
  return a == -kPi ? kPi : a;
}

// An angle brought into [0, period).
double normalise(double a, double period) {
  a = std::fmod(a, period);
  if (a < 0) a += period;
  return a >= period ? 0.0 : a;
}

// Amplitude and phase blended linearly, the phase along the shorter arc.
RaoEntry blend(const RaoEntry& a, const RaoEntry& b, double s) {
  return {a.amplitude + s * (b.amplitude - a.amplitude),
          wrapPhase(a.phase + s * wrapPhase(b.phase - a.phase))};
}

Rao6 blend(const Rao6& a, const Rao6& b, double s) {
  Rao6 out;
  for (int j = 0; j < 6; ++j) out[j] = blend(a[j], b[j], s);
  return out;
}

// A response written as value * cos(theta + phase) with value of either sign, as an RAO entry
// (amplitude >= 0).
RaoEntry fromSigned(double value, double phase) {
  return value >= 0 ? RaoEntry{value, wrapPhase(phase)} : RaoEntry{-value, wrapPhase(phase + kPi)};
}

double sinc(double x) { return std::abs(x) < 1e-4 ? 1 - x * x / 6 : std::sin(x) / x; }

// (sin x - x cos x) / x^2, odd in x; x/3 - x^3/30 near 0.
double firstMomentFactor(double x) {
  return std::abs(x) < 1e-3 ? x / 3 - x * x * x / 30 : (std::sin(x) - x * std::cos(x)) / (x * x);
}

// A single-DOF oscillator's response to a unit static load at frequency ratio r, damping ratio z:
// dynamic amplification and phase lag (0 .. pi).
struct Oscillator {
  double gain, lag;
};
Oscillator oscillator(double oneMinusR2, double twoZetaR) {
  return {1 / std::hypot(oneMinusR2, twoZetaR), std::atan2(twoZetaR, oneMinusR2)};
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& m) {  // of the antisymmetric part
  return 0.5 * Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

Eigen::Matrix3d rotationZ(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// --- CSV -----------------------------------------------------------------------------------------

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t\r") - begin + 1);
}

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(trim(field));
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

std::string formatNumber(double v) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);  // shortest round trip
  return std::string(buffer, result.ptr);
}

// One column's meaning: which quantity and the factor to SI / radians.
struct Column {
  enum Kind { Frequency, Period, Heading, Amplitude, Phase } kind;
  int dof = -1;
  double factor = 1;  // input unit -> rad (headings, phases, rotation amplitudes)
};

bool columnFromName(const std::string& name, Column* c) {
  const double deg = kPi / 180;
  const auto set = [c](Column::Kind kind, int dof, double factor) {
    *c = Column{kind, dof, factor};
    return true;
  };
  if (name == "period_s") return set(Column::Period, -1, 1);
  if (name == "frequency_rad/s") return set(Column::Frequency, -1, 1);
  if (name == "heading_deg") return set(Column::Heading, -1, deg);
  if (name == "heading_rad") return set(Column::Heading, -1, 1);
  for (int j = 0; j < 6; ++j) {
    const std::string dof = kDofNames[j];
    if (name == dof + "_phase_deg") return set(Column::Phase, j, deg);
    if (name == dof + "_phase_rad") return set(Column::Phase, j, 1);
    if (j < 3 && name == dof + "_amp_m/m") return set(Column::Amplitude, j, 1);
    if (j >= 3 && name == dof + "_amp_deg/m") return set(Column::Amplitude, j, deg);
    if (j >= 3 && name == dof + "_amp_rad/m") return set(Column::Amplitude, j, 1);
  }
  return false;
}

}  // namespace

// --- RAO table -----------------------------------------------------------------------------------

RaoTable::RaoTable(std::vector<double> frequencies, std::vector<double> headings,
                   std::vector<Rao6> values) {
  const std::size_t nf = frequencies.size(), nh = headings.size();
  if (nf == 0 || nh == 0 || values.size() != nf * nh) {
    throw std::invalid_argument("RAO table: need frequencies x headings values");
  }
  for (double& h : headings) h = normalise(h, kTwoPi);
  std::vector<std::size_t> fOrder(nf), hOrder(nh);
  std::iota(fOrder.begin(), fOrder.end(), 0);
  std::iota(hOrder.begin(), hOrder.end(), 0);
  std::sort(fOrder.begin(), fOrder.end(), [&](auto a, auto b) { return frequencies[a] < frequencies[b]; });
  std::sort(hOrder.begin(), hOrder.end(), [&](auto a, auto b) { return headings[a] < headings[b]; });
  for (std::size_t f = 0; f < nf; ++f) {
    frequencies_.push_back(frequencies[fOrder[f]]);
    if (!(frequencies_.back() > 0)) throw std::invalid_argument("RAO table: frequencies must be > 0");
    if (f > 0 && frequencies_[f] == frequencies_[f - 1]) {
      throw std::invalid_argument("RAO table: repeated frequency");
    }
  }
  for (std::size_t h = 0; h < nh; ++h) {
    headings_.push_back(headings[hOrder[h]]);
    if (h > 0 && headings_[h] == headings_[h - 1]) {
      throw std::invalid_argument("RAO table: repeated heading (modulo 360 deg)");
    }
  }
  for (std::size_t h = 0; h < nh; ++h) {
    for (std::size_t f = 0; f < nf; ++f) {
      Rao6 v = values[hOrder[h] * nf + fOrder[f]];
      for (RaoEntry& e : v) {
        if (!(e.amplitude >= 0)) throw std::invalid_argument("RAO table: negative amplitude");
        e.phase = wrapPhase(e.phase);
      }
      values_.push_back(v);
    }
  }
}

RaoTable RaoTable::constant(const Rao6& rao) { return RaoTable({1.0}, {0.0}, {rao}); }

Rao6 RaoTable::atHeadingIndex(int heading, double omega) const {
  const int nf = static_cast<int>(frequencies_.size());
  if (omega <= frequencies_.front()) return value(heading, 0);
  if (omega >= frequencies_.back()) return value(heading, nf - 1);
  const int hi = static_cast<int>(
      std::upper_bound(frequencies_.begin(), frequencies_.end(), omega) - frequencies_.begin());
  const double s = (omega - frequencies_[hi - 1]) / (frequencies_[hi] - frequencies_[hi - 1]);
  return blend(value(heading, hi - 1), value(heading, hi), s);
}

Rao6 RaoTable::at(double omega, double relativeHeading) const {
  const int nh = static_cast<int>(headings_.size());
  if (nh == 1) return atHeadingIndex(0, omega);
  const double beta = normalise(relativeHeading, kTwoPi);
  // The bracketing headings, wrapping from the last one round to the first + 2 pi.
  const int upper = static_cast<int>(
      std::upper_bound(headings_.begin(), headings_.end(), beta) - headings_.begin());
  int h0 = upper - 1, h1 = upper;
  double lo, hi;
  if (upper == 0 || upper == nh) {
    h0 = nh - 1;
    h1 = 0;
    lo = headings_.back();
    hi = headings_.front() + kTwoPi;
  } else {
    lo = headings_[h0];
    hi = headings_[h1];
  }
  const double b = (upper == 0) ? beta + kTwoPi : beta;
  return blend(atHeadingIndex(h0, omega), atHeadingIndex(h1, omega), (b - lo) / (hi - lo));
}

RaoTable RaoTable::readCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the RAO table");
  return parseCsv(in, path);
}

RaoTable RaoTable::parseCsv(std::istream& in, const std::string& source) {
  std::vector<Column> columns;
  bool haveHeader = false;
  // (frequency, heading) -> RAOs; std::map orders and finds exact duplicates.
  std::map<std::pair<double, double>, Rao6> cells;
  std::string line;
  int lineNumber = 0;
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error(source + ":" + std::to_string(lineNumber) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++lineNumber;
    const std::string content = trim(line);
    if (content.empty() || content[0] == '#') continue;
    const std::vector<std::string> fields = splitFields(content);
    if (!haveHeader) {
      haveHeader = true;
      int seen[5][6] = {};  // kind x dof (dof 0 for the grid columns)
      for (const std::string& name : fields) {
        Column c{Column::Frequency};
        if (!columnFromName(name, &c)) fail("unknown column '" + name + "'");
        const int dof = std::max(c.dof, 0);
        const int kind = c.kind == Column::Period ? Column::Frequency : c.kind;
        if (seen[kind][dof]++) fail("column '" + name + "' given twice (or in two units)");
        columns.push_back(c);
      }
      if (!seen[Column::Frequency][0]) fail("need a period_s or frequency_rad/s column");
      if (!seen[Column::Heading][0]) fail("need a heading_deg or heading_rad column");
      for (int j = 0; j < 6; ++j) {
        if (!seen[Column::Amplitude][j]) fail(std::string("no amplitude column for ") + kDofNames[j]);
        if (!seen[Column::Phase][j]) fail(std::string("no phase column for ") + kDofNames[j]);
      }
      continue;
    }
    if (fields.size() != columns.size()) {
      fail("expected " + std::to_string(columns.size()) + " fields, found " +
           std::to_string(fields.size()));
    }
    double omega = 0, heading = 0;
    Rao6 rao;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      double v = 0;
      const char* first = fields[i].data();
      const char* last = first + fields[i].size();
      const auto result = std::from_chars(first, last, v);
      if (fields[i].empty() || result.ec != std::errc() || result.ptr != last || !std::isfinite(v)) {
        fail("'" + fields[i] + "' is not a number");
      }
      const Column& c = columns[i];
      switch (c.kind) {
        case Column::Period:
          if (!(v > 0)) fail("periods must be positive");
          omega = kTwoPi / v;
          break;
        case Column::Frequency:
          if (!(v > 0)) fail("frequencies must be positive");
          omega = v;
          break;
        case Column::Heading:  // modulo 360 deg in the file's unit, so 360 deg is exactly 0
          heading = normalise(v, kTwoPi / c.factor) * c.factor;
          break;
        case Column::Amplitude:
          if (v < 0) fail("amplitudes must not be negative");
          rao[c.dof].amplitude = v * c.factor;
          break;
        case Column::Phase:
          rao[c.dof].phase = v * c.factor;
          break;
      }
    }
    heading = normalise(heading, kTwoPi);
    if (!cells.emplace(std::make_pair(omega, heading), rao).second) {
      fail("this frequency and heading were given before");
    }
  }
  if (!haveHeader) {
    lineNumber = 0;
    fail("no header line");
  }
  std::vector<double> frequencies, headings;
  for (const auto& cell : cells) {
    frequencies.push_back(cell.first.first);
    headings.push_back(cell.first.second);
  }
  std::sort(headings.begin(), headings.end());
  headings.erase(std::unique(headings.begin(), headings.end()), headings.end());
  frequencies.erase(std::unique(frequencies.begin(), frequencies.end()), frequencies.end());
  if (cells.size() != frequencies.size() * headings.size()) {
    fail("the rows do not fill the grid of " + std::to_string(frequencies.size()) +
         " frequencies x " + std::to_string(headings.size()) + " headings");
  }
  std::vector<Rao6> values;
  for (double h : headings) {
    for (double w : frequencies) values.push_back(cells.at({w, h}));
  }
  return RaoTable(frequencies, headings, values);
}

void RaoTable::writeCsv(std::ostream& out) const {
  out << "# pipelay RAO table: phase = lead of the motion over the wave elevation at the reference "
         "point\n";
  out << "frequency_rad/s,heading_rad";
  for (int j = 0; j < 6; ++j) {
    out << ',' << kDofNames[j] << (j < 3 ? "_amp_m/m," : "_amp_rad/m,") << kDofNames[j]
        << "_phase_rad";
  }
  out << '\n';
  for (std::size_t h = 0; h < headings_.size(); ++h) {
    for (std::size_t f = 0; f < frequencies_.size(); ++f) {
      out << formatNumber(frequencies_[f]) << ',' << formatNumber(headings_[h]);
      for (const RaoEntry& e : value(static_cast<int>(h), static_cast<int>(f))) {
        out << ',' << formatNumber(e.amplitude) << ',' << formatNumber(e.phase);
      }
      out << '\n';
    }
  }
}

// --- closed-form box RAOs ------------------------------------------------------------------------

Rao6 boxRao(const BoxHull& hull, double omega, double relativeHeading) {
  const double L = hull.length, B = hull.beam, T = hull.draught, g = hull.gravity;
  if (!(L > 0) || !(B > 0) || !(T > 0) || !(g > 0)) {
    throw std::invalid_argument("box RAOs: length, beam, draught and gravity must be positive");
  }
  const double gm = T / 2 + B * B / (12 * T) - hull.kg;
  if (!(gm > 0)) throw std::invalid_argument("box RAOs: GM = T/2 + B^2/(12T) - KG must be positive");
  if (!(omega > 0)) throw std::invalid_argument("box RAOs: the wave frequency must be positive");

  const double k = omega * omega / g;  // deep water
  const double cb = std::cos(relativeHeading), sb = std::sin(relativeHeading);
  const double kc = k * cb, ks = k * sb;  // wave numbers along and across the hull
  const double alpha = 1 - hull.speed / std::sqrt(g * L) * std::sqrt(k * L) * cb;
  if (alpha < 0.2) throw std::domain_error("box RAOs: encounter frequency below 0.2 w");
  const double we = alpha * omega;
  Rao6 rao;

  // Heave and pitch (Jensen, Mansour & Olsen 2004, C_B = 1).
  const double ke = std::abs(kc), sigma = ke * L / 2;
  const double kappa = std::exp(-ke * T);
  const double A = 2 * std::sin(k * B * alpha * alpha / 2) * std::exp(-k * T * alpha * alpha);
  const double f = std::hypot(1 - k * T, A * A / (k * B * alpha * alpha * alpha));
  const double F = kappa * f * sinc(sigma);
  const double G = kappa * f * (6 / L) * firstMomentFactor(sigma);
  const Oscillator heavePitch = oscillator(1 - 2 * k * T * alpha * alpha, A * A / (k * B * alpha * alpha));
  const double slopeSign = (cb > 0) - (cb < 0);
  rao[kHeave] = fromSigned(heavePitch.gain * F, -heavePitch.lag);
  // pitch = -sign(cos beta) eta G a sin(theta - lag): sin -> cos with -pi/2.
  rao[kPitch] = fromSigned(-slopeSign * heavePitch.gain * G, -heavePitch.lag - kPi / 2);

  // Roll: the restoring moment of the waterplane-averaged slope, k sin(beta) g_L g_B a sin(theta).
  const double rGyration = hull.rollGyrationRadius > 0 ? hull.rollGyrationRadius : 0.4 * B;
  const double wRoll = std::sqrt(g * gm) / rGyration;
  const double s = ks * B / 2;
  const double gL = sinc(kc * L / 2);
  const double gB = std::abs(s) < 1e-3 ? 1 - s * s / 10 : 3 * firstMomentFactor(s) / s;
  const double r = we / wRoll;
  const Oscillator roll = oscillator(1 - r * r, 2 * hull.rollDamping * r);
  rao[kRoll] = fromSigned(ks * gL * gB * roll.gain, -roll.lag - kPi / 2);

  // Surge, sway, yaw: Froude-Krylov on the faces over the rigid mass, x = -F / (m w_e^2).
  const double depthMean = -std::expm1(-k * T) / k;  // int_{-T}^0 e^{kz} dz
  const double w2 = we * we;
  rao[kSurge] = fromSigned(2 * g * depthMean * std::sin(kc * L / 2) * sinc(ks * B / 2) / (L * T * w2),
                           -kPi / 2);
  rao[kSway] = fromSigned(2 * g * depthMean * std::sin(ks * B / 2) * sinc(kc * L / 2) / (B * T * w2),
                          -kPi / 2);
  // First moments int xi sin(k xi) over the length and the beam: (L^2/2) q(k L/2).
  const double momentL = L * L / 2 * firstMomentFactor(kc * L / 2);
  const double momentB = B * B / 2 * firstMomentFactor(ks * B / 2);
  const double yawMoment =
      2 * g * depthMean * (std::sin(ks * B / 2) * momentL - std::sin(kc * L / 2) * momentB);
  rao[kYaw] = fromSigned(-12 * yawMoment / (L * B * T * (L * L + B * B) * w2), 0);
  return rao;
}

RaoFunction boxRaoFunction(const BoxHull& hull) {
  return [hull](double omega, double heading) { return boxRao(hull, omega, heading); };
}

// --- rigid-body motion ---------------------------------------------------------------------------

RotationJet rotationJet(const Eigen::Vector3d& angles, const Eigen::Vector3d& rates,
                        const Eigen::Vector3d& accelerations) {
  // One factor about a fixed axis e: F = R_e(q), dF/dt = F ~e q', d2F/dt2 = F (~e~e q'^2 + ~e q'').
  RotationJet f[3];
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(i);
    const Eigen::Matrix3d K = skew(axis);
    f[i].r = Eigen::AngleAxisd(angles[i], axis).toRotationMatrix();
    f[i].rDot = f[i].r * K * rates[i];
    f[i].rDDot = f[i].r * (K * K * rates[i] * rates[i] + K * accelerations[i]);
  }
  const RotationJet& z = f[2];
  const RotationJet& y = f[1];
  const RotationJet& x = f[0];
  RotationJet out;
  out.r = z.r * y.r * x.r;
  out.rDot = z.rDot * y.r * x.r + z.r * y.rDot * x.r + z.r * y.r * x.rDot;
  out.rDDot = z.rDDot * y.r * x.r + z.r * y.rDDot * x.r + z.r * y.r * x.rDDot +
              2 * (z.rDot * y.rDot * x.r + z.rDot * y.r * x.rDot + z.r * y.rDot * x.rDot);
  return out;
}

VesselMotion::VesselMotion(const VesselPlacement& placement)
    : placement_(placement), headingRotation_(rotationZ(placement.heading)) {}

VesselMotion::VesselMotion(const VesselPlacement& placement, const WaveField& waves,
                           const RaoFunction& rao)
    : VesselMotion(placement) {
  waveRamp_ = waves.ramp();
  const Eigen::Vector3d forward = headingRotation_.col(0);
  for (const WaveComponent& c : waves.components()) {
    const Eigen::Vector3d d(std::cos(c.direction), std::sin(c.direction), 0);
    ComponentResponse r;
    // theta(t) = w t - k d.(x0 + U t e) + eps = w_e t + phase0.
    r.encounterFrequency = c.frequency - c.waveNumber * placement.speed * d.dot(forward);
    r.phase0 = c.phase - c.waveNumber * d.dot(placement.reference);
    const Rao6 values = rao(c.frequency, c.direction - placement.heading);
    for (int j = 0; j < 6; ++j) {
      r.amplitude[j] = values[j].amplitude * c.amplitude;
      r.phase[j] = values[j].phase;
    }
    responses_.push_back(r);
  }
  const int n = static_cast<int>(responses_.size());
  const int stride = (n + kQuad - 1) / kQuad * kQuad;
  arrays_.stride = stride;
  arrays_.frequency.assign(stride, 0.0);
  arrays_.phase0.assign(stride, 0.0);
  arrays_.inPhase.assign(6 * stride, 0.0);
  arrays_.quadrature.assign(6 * stride, 0.0);
  for (int i = 0; i < n; ++i) {
    const ComponentResponse& r = responses_[i];
    arrays_.frequency[i] = r.encounterFrequency;
    arrays_.phase0[i] = r.phase0;
    for (int j = 0; j < 6; ++j) {
      arrays_.inPhase[j * stride + i] = r.amplitude[j] * std::cos(r.phase[j]);
      arrays_.quadrature[j * stride + i] = r.amplitude[j] * std::sin(r.phase[j]);
    }
  }
}

PIPELAY_SEA_KERNEL VesselDofs VesselMotion::dofs(double t) const {
  // The cosine and sine of each component's phase in one vectorised pass (libm's, one pair at a
  // time, cost as much as a Newton iteration of the 20-element J-lay), in scratch arrays kept per
  // thread (no allocation per call; const calls may run in parallel). Per degree of freedom, with
  // p = A cos(zeta), q = A sin(zeta) and c, s those of theta = w_e t + phase0:
  //   xi = sum p c - q s,   xi' = -sum w_e (p s + q c),   xi'' = -sum w_e^2 (p c - q s).
  const int m = arrays_.stride;
  thread_local std::vector<double> theta, c, s;
  for (std::vector<double>* v : {&theta, &c, &s}) v->resize(m);
  for (int i = 0; i < m; ++i) theta[i] = arrays_.frequency[i] * t + arrays_.phase0[i];
  sineCosine(theta.data(), m, c.data(), s.data());
  VesselDofs out;
  for (int j = 0; j < 6; ++j) {
    Quad value{}, rate{}, acceleration{};
    for (int i = 0; i < m; i += kQuad) {
      const Quad p = quadAt(arrays_.inPhase.data(), j * m + i);
      const Quad q = quadAt(arrays_.quadrature.data(), j * m + i);
      const Quad cosine = quadAt(c.data(), i), sine = quadAt(s.data(), i);
      const Quad w = quadAt(arrays_.frequency.data(), i);
      const Quad inPhase = p * cosine - q * sine;
      value += inPhase;
      rate -= w * (p * sine + q * cosine);
      acceleration -= (w * w) * inPhase;
    }
    out.value[j] = total(value);
    out.rate[j] = total(rate);
    out.acceleration[j] = total(acceleration);
  }
  // The sea's ramp-in (wave_field.h) ramps the vessel's wave response too: (r xi)' = r xi' + r' xi.
  if (waveRamp_ > 0) {
    const RampFactor f = seaRamp(waveRamp_, t);
    const Vector6d x = out.value, v = out.rate, a = out.acceleration;
    out.value = f.value * x;
    out.rate = f.value * v + f.rate * x;
    out.acceleration = f.value * a + 2 * f.rate * v + f.acceleration * x;
  }
  return out;
}

Eigen::Vector3d VesselMotion::meanReference(double t) const {
  return placement_.reference + placement_.speed * t * headingRotation_.col(0);
}

PointMotion VesselMotion::pointMotion(const Eigen::Vector3d& offset, double t) const {
  const VesselDofs q = dofs(t);
  const RotationJet R = rotationJet(q.value.tail<3>(), q.rate.tail<3>(), q.acceleration.tail<3>());
  const Eigen::Matrix3d& Rv = headingRotation_;
  PointMotion out;
  out.position = meanReference(t) + Rv * (q.value.head<3>() + R.r * offset);
  out.velocity = placement_.speed * Rv.col(0) + Rv * (q.rate.head<3>() + R.rDot * offset);
  out.acceleration = Rv * (q.acceleration.head<3>() + R.rDDot * offset);
  out.rotation = Rv * R.r;
  // ~omega = R' R^T and ~alpha = d/dt(R' R^T) = R'' R^T + R' R'^T, in vessel mean axes, then global.
  out.angularVelocity = Rv * vee(R.rDot * R.r.transpose());
  out.angularAcceleration =
      Rv * vee(R.rDDot * R.r.transpose() + R.rDot * R.rDot.transpose());
  return out;
}

}  // namespace pipelay
