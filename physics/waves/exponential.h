// e^x of many arguments at once, for the wave field's depth profiles (e^{kz}, one per component per
// point). glibc's exp is correctly rounded but costs a call each and does not vectorise; this is
// fdlibm's method (e_exp.c) without its slow paths: x = n ln2 + r with |r| <= ln2 / 2 (ln2 in two
// parts, n ln2_hi exact), fdlibm's rational approximation of e^r there, then 2^n written into the
// exponent bits. Within 1 ulp of the exact values (tests/waves_test.cpp checks against glibc) for
// |x| <= kFastExpLimit, where 2^n and the result stay normal; other arguments (e^{kz} < 1e-307, far
// below short waves) go to glibc. Branch-free, so that the compiler vectorises it.
#pragma once

#include <cmath>
#include <cstdint>

#include "waves/sine_cosine.h"  // bitsOf, fromBits, beyond

namespace pipelay {

constexpr double kFastExpLimit = 708.0;

// e[i] = exp(x[i]) for i < n.
inline void exponential(const double* x, int n, double* e) {
  constexpr double invLn2 = 1.44269504088896338700e+00;
  constexpr double ln2Hi = 6.93147180369123816490e-01;  // 21 trailing zero bits: n ln2Hi is exact
  constexpr double ln2Lo = 1.90821492927058770002e-10;
  constexpr double roundingShift = 6755399441055744.0;  // 1.5 * 2^52
  const std::uint64_t limitBits = bitsOf(kFastExpLimit);
  std::uint64_t outside = 0;
  for (int i = 0; i < n; ++i) {
    // As in sineCosine: the shift rounds x / ln2 to the nearest integer and keeps its low bits.
    const double shifted = x[i] * invLn2 + roundingShift;
    const double k = shifted - roundingShift;
    const double hi = x[i] - k * ln2Hi, lo = k * ln2Lo;
    const double r = hi - lo;
    const double t = r * r;
    const double c =
        r - t * (1.66666666666666019037e-01 +
                 t * (-2.77777777770155933842e-03 +
                      t * (6.61375632143793436117e-05 +
                           t * (-1.65339022054652515390e-06 + t * 4.13813679705723846039e-08))));
    const double expR = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    // 2^k: k + 1023 in the exponent field, from k's low bits (|k| <= 1021 here).
    e[i] = expR * fromBits((bitsOf(shifted) + 1023) << 52);
    outside |= beyond(x[i], limitBits);
  }
  if (outside == 0) return;
  for (int i = 0; i < n; ++i) e[i] = std::exp(x[i]);
}

}  // namespace pipelay
