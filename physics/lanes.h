// Lanes: eight doubles that every arithmetic operation treats at once, one per element, as an
// Eigen scalar. A kernel written once for a scalar type S (the beam's corotational element,
// Morison's and buoyancy's loads) runs for one element with S = double and for eight with S = Lanes, each Lanes operation one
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
#ifdef __AVX512F__
#include <immintrin.h>
#endif

namespace pipelay {

struct Lanes {
  static constexpr int kCount = 8;
  typedef double Vector __attribute__((vector_size(8 * kCount)));
  typedef std::int64_t Mask __attribute__((vector_size(8 * kCount)));

  Vector v;

  Lanes() = default;  // uninitialised, as a double: Eigen's matrices of Lanes are not zeroed
  // Implicit, as Eigen expects of a scalar: a broadcast (Eigen's Scalar(0), 0.5 * v, ...).
  Lanes(double x) : v{x, x, x, x, x, x, x, x} {}
  Lanes(int x) : Lanes(static_cast<double>(x)) {}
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
inline Lanes::Mask operator<=(const Lanes& a, const Lanes& b) { return a.v <= b.v; }

// a where the mask is set, else b.
inline Lanes select(const Lanes::Mask& m, const Lanes& a, const Lanes& b) {
  return Lanes(m ? a.v : b.v);
}

inline Lanes sqrt(const Lanes& a) {
  Lanes r;
  for (int i = 0; i < Lanes::kCount; ++i) r.v[i] = std::sqrt(a.v[i]);
  return r;
}
inline Lanes abs(const Lanes& a) { return select(a < Lanes(0.0), -a, a); }
// Whether the mask holds in every lane.
inline bool all(const Lanes::Mask& m) {
  std::int64_t every = -1;
  for (int i = 0; i < Lanes::kCount; ++i) every &= m[i];
  return every != 0;
}

// out[l][k] = in[k][l] for k < n and l < count, or out[l][k] += in[k][l] where add[l]: a kernel's
// results, lane by lane, into each element's own storage. With AVX-512 eight values at a time by
// an 8x8 transpose in registers (24 shuffles per 64 values, where the compiler's strided gathers
// took 56 and made this half the cost of a Morison element's evaluation).
inline void transposeLanes(const Lanes* in, int n, int count, double* const* out, const bool* add) {
  int k = 0;
#ifdef __AVX512F__
  const __m512i pairsLow = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i pairsHigh = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  const __m512i halvesLow = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
  const __m512i halvesHigh = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  const auto store = [&](int l, __m512d v) {
    if (l >= count) return;
    double* to = out[l] + k;
    _mm512_storeu_pd(to, add[l] ? _mm512_add_pd(_mm512_loadu_pd(to), v) : v);
  };
  for (; k + 8 <= n; k += 8) {
    __m512d r[8];
    for (int i = 0; i < 8; ++i) r[i] = _mm512_loadu_pd(in[k + i].data());
    // r[i] holds value k + i of every lane; lane l of the result wants lane l of each r[i].
    __m512d t[8];
    for (int i = 0; i < 4; ++i) {
      t[2 * i] = _mm512_unpacklo_pd(r[2 * i], r[2 * i + 1]);      // lanes 0 2 4 6 of the pair
      t[2 * i + 1] = _mm512_unpackhi_pd(r[2 * i], r[2 * i + 1]);  // lanes 1 3 5 7
    }
    __m512d u[8];
    for (int h = 0; h < 2; ++h) {  // values k..k+3, then k+4..k+7
      const __m512d* p = t + 4 * h;
      u[4 * h + 0] = _mm512_permutex2var_pd(p[0], pairsLow, p[2]);   // lanes 0, 4
      u[4 * h + 1] = _mm512_permutex2var_pd(p[0], pairsHigh, p[2]);  // lanes 2, 6
      u[4 * h + 2] = _mm512_permutex2var_pd(p[1], pairsLow, p[3]);   // lanes 1, 5
      u[4 * h + 3] = _mm512_permutex2var_pd(p[1], pairsHigh, p[3]);  // lanes 3, 7
    }
    const int lane[4][2] = {{0, 4}, {2, 6}, {1, 5}, {3, 7}};
    for (int j = 0; j < 4; ++j) {
      store(lane[j][0], _mm512_permutex2var_pd(u[j], halvesLow, u[4 + j]));
      store(lane[j][1], _mm512_permutex2var_pd(u[j], halvesHigh, u[4 + j]));
    }
  }
#endif
  for (; k < n; ++k)
    for (int l = 0; l < count; ++l) out[l][k] = add[l] ? out[l][k] + in[k][l] : in[k][l];
}

inline void unpackLanes(const Lanes* in, int n, int count, double* const* out) {
  const bool add[Lanes::kCount] = {};
  transposeLanes(in, n, count, out, add);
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
