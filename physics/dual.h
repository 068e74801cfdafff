// A first-order forward-mode number: value and gradient with respect to N variables. Loads whose
// tangent is their plain derivative (buoyancy, ...) evaluate their nodal forces on these; the
// gradients are the rows of the tangent, exact, with nothing derived by hand. N = 0 is the same
// arithmetic on values alone (a zero-size gradient), for residual-only evaluations.
#pragma once

#include <Eigen/Dense>
#include <cmath>

// g++ -O2 calls the 12-wide operations out of line otherwise, and the calls (and the copies of
// their results) were most of the buoyancy and Morison loads' time.
#define PIPELAY_DUAL_INLINE __attribute__((always_inline)) inline

namespace pipelay {

template <int N>
struct Dual {
  using Gradient = Eigen::Matrix<double, N, 1>;
  double v = 0;
  Gradient g;

  PIPELAY_DUAL_INLINE Dual() { zeroGradient(); }
  PIPELAY_DUAL_INLINE Dual(double value) : v(value) {  // NOLINT: constants mix freely with variables
    zeroGradient();
  }
  static PIPELAY_DUAL_INLINE Dual variable(int i, double value) {
    Dual d(value);
    if constexpr (N > 0) d.g[i] = 1.0;
    return d;
  }
  // The result of an operation: value v, gradient entries g[i] = entry(i), with no zero fill
  // first. Plain loops, unrolled (half the time of rolled ones): g++ does not inline Eigen's own
  // assignment of a 12-entry expression.
  template <typename Entry>
  PIPELAY_DUAL_INLINE Dual(double value, Entry entry) : v(value) {
#pragma GCC unroll 16
    for (int i = 0; i < N; ++i) g[i] = entry(i);
  }
  PIPELAY_DUAL_INLINE Dual& operator+=(const Dual& a) {
    v += a.v;
#pragma GCC unroll 16
    for (int i = 0; i < N; ++i) g[i] += a.g[i];
    return *this;
  }
  PIPELAY_DUAL_INLINE Dual& operator-=(const Dual& a) {
    v -= a.v;
#pragma GCC unroll 16
    for (int i = 0; i < N; ++i) g[i] -= a.g[i];
    return *this;
  }

 private:
  // Unrolled into plain stores: as a loop, or as Eigen's setZero, g++ makes it a memset and does
  // that with `rep stos`, which costs tens of cycles for these few bytes.
  PIPELAY_DUAL_INLINE void zeroGradient() {
#pragma GCC unroll 16
    for (int i = 0; i < N; ++i) g[i] = 0.0;
  }
};

template <int N> PIPELAY_DUAL_INLINE Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  return {a.v + b.v, [&](int i) { return a.g[i] + b.g[i]; }};
}
template <int N> PIPELAY_DUAL_INLINE Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) {
  return {a.v - b.v, [&](int i) { return a.g[i] - b.g[i]; }};
}
template <int N> PIPELAY_DUAL_INLINE Dual<N> operator-(const Dual<N>& a) {
  return {-a.v, [&](int i) { return -a.g[i]; }};
}
template <int N> PIPELAY_DUAL_INLINE Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  return {a.v * b.v, [&](int i) { return a.v * b.g[i] + b.v * a.g[i]; }};
}
template <int N> PIPELAY_DUAL_INLINE Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {
  const double v = a.v / b.v;
  return {v, [&](int i) { return (a.g[i] - v * b.g[i]) / b.v; }};
}
// Mixed with plain numbers (template deduction does not convert, so spell them out).
template <int N> PIPELAY_DUAL_INLINE Dual<N> operator*(double s, const Dual<N>& a) {
  return {s * a.v, [&](int i) { return s * a.g[i]; }};
}
template <int N> PIPELAY_DUAL_INLINE Dual<N> operator*(const Dual<N>& a, double s) { return s * a; }
template <int N> PIPELAY_DUAL_INLINE Dual<N> operator+(const Dual<N>& a, double s) {
  return {a.v + s, [&](int i) { return a.g[i]; }};
}
template <int N> PIPELAY_DUAL_INLINE Dual<N> operator+(double s, const Dual<N>& a) { return a + s; }
template <int N> PIPELAY_DUAL_INLINE Dual<N> operator-(const Dual<N>& a, double s) {
  return {a.v - s, [&](int i) { return a.g[i]; }};
}
template <int N> PIPELAY_DUAL_INLINE Dual<N> operator-(double s, const Dual<N>& a) {
  return {s - a.v, [&](int i) { return -a.g[i]; }};
}
template <int N> PIPELAY_DUAL_INLINE Dual<N> operator/(double s, const Dual<N>& a) {
  const double v = s / a.v, dv = -v / a.v;
  return {v, [&](int i) { return dv * a.g[i]; }};
}
template <int N> PIPELAY_DUAL_INLINE Dual<N> sqrt(const Dual<N>& a) {
  const double v = std::sqrt(a.v), dv = 2 * v;
  return {v, [&](int i) { return a.g[i] / dv; }};
}
template <int N> PIPELAY_DUAL_INLINE Dual<N> max0(const Dual<N>& a) {
  return a.v > 0 ? a : Dual<N>(0.0);
}

// A 3-vector of duals with the operations the loads need.
template <int N>
struct DualVector3 {
  Dual<N> c[3];
  DualVector3() = default;
  PIPELAY_DUAL_INLINE DualVector3(const Eigen::Vector3d& v)  // NOLINT: constant vectors mix freely
      : c{Dual<N>(v[0]), Dual<N>(v[1]), Dual<N>(v[2])} {}
  // The vector of components c[i] = component(i), each built in place (not copied there).
  template <typename Component>
  static PIPELAY_DUAL_INLINE DualVector3 of(Component component) {
    return DualVector3(Componentwise{}, component);
  }
  // A constant vector plus variables offset..offset+2 added to it (a perturbed position).
  static PIPELAY_DUAL_INLINE DualVector3 perturbed(const Eigen::Vector3d& v, int offset) {
    return of([&](int i) { return Dual<N>::variable(offset + i, v[i]); });
  }
  // A constant direction turned by the spin variables offset..offset+2: t + w x t, to first order.
  static PIPELAY_DUAL_INLINE DualVector3 spun(const Eigen::Vector3d& t, int offset) {
    DualVector3 r(t);
    if constexpr (N > 0) {
      const Eigen::Matrix3d dt = -skewOf(t);  // d(w x t)/dw = -~t
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r.c[i].g[offset + j] = dt(i, j);
    }
    return r;
  }
  Eigen::Vector3d value() const { return {c[0].v, c[1].v, c[2].v}; }
  PIPELAY_DUAL_INLINE DualVector3& operator+=(const DualVector3& a) {
    for (int i = 0; i < 3; ++i) c[i] += a.c[i];
    return *this;
  }
  PIPELAY_DUAL_INLINE DualVector3& operator-=(const DualVector3& a) {
    for (int i = 0; i < 3; ++i) c[i] -= a.c[i];
    return *this;
  }

 private:
  struct Componentwise {};
  template <typename Component>
  PIPELAY_DUAL_INLINE DualVector3(Componentwise, Component component)
      : c{component(0), component(1), component(2)} {}
  static Eigen::Matrix3d skewOf(const Eigen::Vector3d& v) {
    Eigen::Matrix3d s;
    s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return s;
  }
};

template <int N>
PIPELAY_DUAL_INLINE DualVector3<N> operator+(const DualVector3<N>& a, const DualVector3<N>& b) {
  return DualVector3<N>::of([&](int i) { return a.c[i] + b.c[i]; });
}
template <int N>
PIPELAY_DUAL_INLINE DualVector3<N> operator-(const DualVector3<N>& a, const DualVector3<N>& b) {
  return DualVector3<N>::of([&](int i) { return a.c[i] - b.c[i]; });
}
template <int N>
PIPELAY_DUAL_INLINE DualVector3<N> operator*(const Dual<N>& s, const DualVector3<N>& a) {
  return DualVector3<N>::of([&](int i) { return s * a.c[i]; });
}
template <int N>
PIPELAY_DUAL_INLINE DualVector3<N> operator*(double s, const DualVector3<N>& a) {
  return DualVector3<N>::of([&](int i) { return s * a.c[i]; });
}
template <int N>
PIPELAY_DUAL_INLINE Dual<N> dot(const DualVector3<N>& a, const DualVector3<N>& b) {
  return a.c[0] * b.c[0] + a.c[1] * b.c[1] + a.c[2] * b.c[2];
}
template <int N>
PIPELAY_DUAL_INLINE DualVector3<N> cross(const DualVector3<N>& a, const DualVector3<N>& b) {
  return DualVector3<N>::of([&](int i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    return a.c[j] * b.c[k] - a.c[k] * b.c[j];
  });
}

}  // namespace pipelay

#undef PIPELAY_DUAL_INLINE
