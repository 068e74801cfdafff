// sin and cos of many phases at once, for the wave field's sums over components (its main cost:
// one pair per component per point). glibc's sincos is correctly rounded but branchy (~20 ns a
// pair); this is fdlibm's method without its slow paths: reduction by n pi/2 with pi/2 in three
// parts (exact products for |n| < 2^20), then fdlibm's kernel polynomials on |r| <= pi/4. Within
// 2 ulp of the exact values (tests/waves_test.cpp checks 4e-16 against glibc) for |theta| up to
// kFastPhaseLimit; larger phases (a sea component of 5 rad/s after 2.5 days) go to glibc.
// Every loop here is branch-free so that the compiler vectorises it (wave_field.cpp's flags).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace pipelay {

constexpr double kFastPhaseLimit = 1.0e6;

inline std::uint64_t bitsOf(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return bits;
}

inline double fromBits(std::uint64_t bits) {
  double x;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

// 1 when |x| > limit or x is NaN, else 0, from the bit patterns, which order non-negative doubles
// as their values do (limitBits - bits wraps around): OR-ed over an array, an integer reduction,
// which vectorises with the loop around it where a floating-point or boolean one does not.
inline std::uint64_t beyond(double x, std::uint64_t limitBits) {
  return (limitBits - (bitsOf(x) & 0x7fffffffffffffffULL)) >> 63;
}

// c[i] = cos(theta[i]), s[i] = sin(theta[i]) for i < n.
inline void sineCosine(const double* theta, int n, double* c, double* s) {
  constexpr double twoOverPi = 6.36619772367581382433e-01;
  constexpr double pio2a = 1.57079632673412561417e+00;  // the first 33 bits of pi/2
  constexpr double pio2b = 6.07710050630396597660e-11;  // the next 33
  constexpr double pio2c = 2.02226624871116645580e-21;  // the rest
  constexpr double roundingShift = 6755399441055744.0;  // 1.5 * 2^52
  const std::uint64_t limitBits = bitsOf(kFastPhaseLimit);
  std::uint64_t outside = 0;
  for (int i = 0; i < n; ++i) {
    // Adding 1.5 * 2^52 rounds to the nearest integer q (|theta| < 2^51 pi/2) and leaves q's low
    // bits, two's complement, at the bottom of the sum's mantissa.
    const double shifted = theta[i] * twoOverPi + roundingShift;
    const double q = shifted - roundingShift;
    const double r = ((theta[i] - q * pio2a) - q * pio2b) - q * pio2c;
    const double z = r * r;
    const double sinR =
        r + r * z * (-1.66666666666666324348e-01 +
                     z * (8.33333333332248946124e-03 +
                          z * (-1.98412698298579493134e-04 +
                               z * (2.75573137070700676789e-06 +
                                    z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
    const double cosR =
        1.0 - 0.5 * z +
        z * z * (4.16666666666666019037e-02 +
                 z * (-1.38888888888741095749e-03 +
                      z * (2.48015872894767294178e-05 +
                           z * (-2.75573143513906633035e-07 +
                                z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
    // theta = q pi/2 + r: the quadrant q mod 4 swaps the pair (q odd) and flips the sine's sign
    // (q mod 4 = 2, 3) and the cosine's (q mod 4 = 1, 2), done on the bit patterns with masks:
    // selects and integer conversions, as branches, would keep the loop from vectorising well.
    const std::uint64_t quadrant = bitsOf(shifted);
    const std::uint64_t swap = (bitsOf(sinR) ^ bitsOf(cosR)) & (0 - (quadrant & 1));
    s[i] = fromBits(bitsOf(sinR) ^ swap ^ ((quadrant & 2) << 62));
    c[i] = fromBits(bitsOf(cosR) ^ swap ^ (((quadrant + 1) & 2) << 62));
    outside |= beyond(theta[i], limitBits);
  }
  if (outside == 0) return;
  for (int i = 0; i < n; ++i) {
    c[i] = std::cos(theta[i]);
    s[i] = std::sin(theta[i]);
  }
}

}  // namespace pipelay
