// Four doubles as one vector (eight in an AVX-512 build), for the sums over sea components
// (wave_field.cpp, vessel_motion.cpp), and the attribute that compiles those loops for two
// instruction sets.
//
// The compilers do not vectorise a floating-point sum by themselves (that reorders its additions),
// so the sums are written four components at a time with GCC's vector extension: one AVX2
// register, or two SSE2 ones in the baseline x86-64 build (the compiler splits each operation),
// the same additions in the same order either way. An x86-64-v4 build sums eight at a time in one
// AVX-512 register (its sums differ from the others' in the last bits; the sea's module time of
// the J-lay drops by 7 %).
//
// PIPELAY_SEA_KERNEL marks the functions that loop over the components (theirs and the inline
// sineCosine / exponential they call): GCC compiles each twice, for baseline x86-64 and for
// x86-64-v3 (AVX2, FMA), and the dynamic loader picks the clone the processor runs, once per
// process (target_clones, an ifunc), so the binary still runs on any x86-64. The x86-64-v3 clone
// fuses a * b + c into one rounding, so its results differ from the baseline's in the last bits.
// A build for x86-64-v3 or v4 as a whole (CMakeLists.txt, PIPELAY_X86_64_LEVEL) needs no second
// clone.
#pragma once

namespace pipelay {

#if defined(__AVX512F__)
constexpr int kQuad = 8;  // one AVX-512 register
using Quad = double __attribute__((vector_size(64)));
#else
constexpr int kQuad = 4;
using Quad = double __attribute__((vector_size(32)));
#endif

// kQuad doubles from v[i] on: a reference, not a value, so that no function passes a vector by
// value (a 32-byte one's ABI differs between the two clones); aligned(8): std::vector aligns its
// data to 16 bytes only, and may_alias: the arrays are written as doubles.
using QuadInMemory = double __attribute__((vector_size(kQuad * 8), aligned(8), __may_alias__));
inline const QuadInMemory& quadAt(const double* v, int i) {
  return *reinterpret_cast<const QuadInMemory*>(v + i);
}

inline double total(const Quad& q) {
  double sum = (q[0] + q[1]) + (q[2] + q[3]);
  if constexpr (kQuad == 8) sum += (q[4] + q[5]) + (q[6] + q[7]);
  return sum;
}

}  // namespace pipelay

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !(defined(__AVX2__) && defined(__FMA__))
#define PIPELAY_SEA_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define PIPELAY_SEA_KERNEL
#endif
