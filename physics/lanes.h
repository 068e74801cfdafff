// Lanes: eight doubles that every arithmetic operation treats at once, one per element, as an
// Eigen scalar. A kernel written once for a scalar type S (the beam's corotational element) then
// runs for one element with S = double and for eight with S = Lanes, each Lanes operation one
// AVX-512 instruction (two AVX2 or four SSE2 ones on processors without it: GCC's vector
// extensions lower the width to what the target has). Every lane follows the same operations in
// the same order, so a lane's result does not depend on the lane it sits in or on its neighbours.
//
// A comparison gives a Mask (all bits set in the lanes where it holds), which select() turns into
// values. Other decisions on data are the kernel's: one branch where all lanes agree, else lane by
// lane.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace pipelay {

struct Lanes {
  static constexpr int kCount = 8;
  typedef double Vector __attribute__((vector_size(8 * kCount)));
  typedef std::int64_t Mask __attribute__((vector_size(8 * kCount)));

  Vector v;

  Lanes() = default;  // uninitialised, as a double: Eigen's matrices of Lanes are not zeroed
  Lanes(double x) : v{x, x, x, x, x, x, x, x} {}  // NOLINT: a scalar broadcast, as Eigen expects
  Lanes(int x) : Lanes(static_cast<double>(x)) {}  // NOLINT: Eigen's Scalar(0), Scalar(1)
  explicit Lanes(Vector x) : v(x) {}

  double operator[](int i) const { return v[i]; }
  // The lanes as an array: Lanes are laid out as eight contiguous doubles.
  const double* data() const { return reinterpret_cast<const double*>(&v); }
  void set(int i, double x) { v[i] = x; }

  Lanes& operator+=(const Lanes& o) { v += o.v; return *this; }
  Lanes& operator-=(const Lanes& o) { v -= o.v; return *this; }
  Lanes& operator*=(const Lanes& o) { v *= o.v; return *this; }
  Lanes& operator/=(const Lanes& o) { v /= o.v; return *this; }
};

inline Lanes operator+(const Lanes& a, const Lanes& b) { return Lanes(a.v + b.v); }
inline Lanes operator-(const Lanes& a, const Lanes& b) { return Lanes(a.v - b.v); }
inline Lanes operator*(const Lanes& a, const Lanes& b) { return Lanes(a.v * b.v); }
inline Lanes operator/(const Lanes& a, const Lanes& b) { return Lanes(a.v / b.v); }
inline Lanes operator-(const Lanes& a) { return Lanes(-a.v); }
inline Lanes operator+(double a, const Lanes& b) { return Lanes(a + b.v); }
inline Lanes operator-(double a, const Lanes& b) { return Lanes(a - b.v); }
inline Lanes operator*(double a, const Lanes& b) { return Lanes(a * b.v); }
inline Lanes operator/(double a, const Lanes& b) { return Lanes(a / b.v); }
inline Lanes operator+(const Lanes& a, double b) { return Lanes(a.v + b); }
inline Lanes operator-(const Lanes& a, double b) { return Lanes(a.v - b); }
inline Lanes operator*(const Lanes& a, double b) { return Lanes(a.v * b); }
inline Lanes operator/(const Lanes& a, double b) { return Lanes(a.v / b); }

inline Lanes::Mask operator<(const Lanes& a, const Lanes& b) { return a.v < b.v; }

// a where the mask is set, else b.
inline Lanes select(const Lanes::Mask& m, const Lanes& a, const Lanes& b) {
  return Lanes(m ? a.v : b.v);
}

inline Lanes sqrt(const Lanes& a) {
  Lanes r;
  for (int i = 0; i < Lanes::kCount; ++i) r.v[i] = std::sqrt(a.v[i]);
  return r;
}
// max over the lanes of |a|; NaN when a lane is NaN.
inline double largestMagnitude(const Lanes& a) {
  double r = 0;
  for (int i = 0; i < Lanes::kCount; ++i) {
    const double x = std::abs(a.v[i]);
    r = (x > r || std::isnan(x)) ? x : r;
    if (std::isnan(r)) return r;
  }
  return r;
}

}  // namespace pipelay

namespace Eigen {
template <>
struct NumTraits<pipelay::Lanes> : GenericNumTraits<double> {
  typedef pipelay::Lanes Real;
  typedef pipelay::Lanes NonInteger;
  typedef pipelay::Lanes Nested;
  typedef pipelay::Lanes Literal;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    // One instruction each, as for a double: Eigen unrolls the small fixed-size loops by these.
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1
  };
};
// double * Lanes and Lanes * double in Eigen expressions (0.5 * v): a Lanes.
template <typename BinaryOp>
struct ScalarBinaryOpTraits<pipelay::Lanes, double, BinaryOp> {
  typedef pipelay::Lanes ReturnType;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, pipelay::Lanes, BinaryOp> {
  typedef pipelay::Lanes ReturnType;
};
}  // namespace Eigen
