#pragma once
// The AVX2 vocabulary of the filter kernels (internal to
// arma_filter_avx2.cpp and arma_augmented_avx2.cpp): four doubles to a
// vector, the attributes that compile a kernel for AVX2 on a generic
// build, and the few operations GCC's vector extensions do not spell.
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define DRIFTFLOW_HAVE_AVX2_KERNELS 1
#endif

#ifdef DRIFTFLOW_HAVE_AVX2_KERNELS

namespace model_identifier::arma_filter::detail::vector_ops {

constexpr int kLanes = 4;
using V = double __attribute__((vector_size(32)));
using Bits = long long __attribute__((vector_size(32)));

#define DRIFTFLOW_AVX2 __attribute__((target("avx2")))
// The loops of a step over the state and the vectors unrolled whole, so
// that the state stays in registers from step to step instead of going
// through memory (up to twice as fast where the state is large).
#if defined(__clang__)
#define DRIFTFLOW_UNROLL _Pragma("unroll")
#else
#define DRIFTFLOW_UNROLL _Pragma("GCC unroll 16")
#endif
// The helpers are inlined into the kernels, so no vector crosses a call.
#define DRIFTFLOW_AVX2_INLINE __attribute__((target("avx2"), always_inline))

DRIFTFLOW_AVX2_INLINE inline V splat(double x) { return V{x, x, x, x}; }
DRIFTFLOW_AVX2_INLINE inline V abs_of(V x) {
  return (V)((Bits)x & Bits{0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL,
                            0x7fffffffffffffffLL});
}
// std::max(a, b) is (a < b) ? b : a.
DRIFTFLOW_AVX2_INLINE inline V max_of(V a, V b) { return a < b ? b : a; }
DRIFTFLOW_AVX2_INLINE inline int mask_of(Bits m) { return _mm256_movemask_pd((__m256d)m); }

}  // namespace model_identifier::arma_filter::detail::vector_ops

#endif
