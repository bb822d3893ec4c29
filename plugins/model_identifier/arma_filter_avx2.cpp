#include "arma_filter_avx2.hpp"

#include <cmath>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define DRIFTFLOW_HAVE_AVX2_KERNELS 1
#endif

namespace model_identifier::arma_filter::detail {

#ifdef DRIFTFLOW_HAVE_AVX2_KERNELS

bool have_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}

namespace {

constexpr int kLanes = 4;
using V = double __attribute__((vector_size(32)));
using Bits = long long __attribute__((vector_size(32)));

#define DRIFTFLOW_AVX2 __attribute__((target("avx2")))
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

}  // namespace

namespace {

template <int R>
DRIFTFLOW_AVX2 void chandrasekhar_kernel(Filter<R>* const* f, std::size_t count,
                                         std::span<const double> y, double shift, bool ones) {
  V phi[R], ay[R], a1[R], k[R], wv[R], mm, f_prev, inv_f_prev, syy, sy1, s11, product;
  double log_sum[kLanes];
  int pending[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    const Filter<R>& in = *f[static_cast<std::size_t>(l) < count ? l : 0];
    for (int i = 0; i < R; ++i) {
      phi[i][l] = in.phi[i], ay[i][l] = in.ay[i], a1[i][l] = in.a1[i];
      k[i][l] = in.k[i], wv[i][l] = in.wv[i];
    }
    mm[l] = in.mm, f_prev[l] = in.f_prev, inv_f_prev[l] = in.inv_f_prev;
    syy[l] = in.sums.syy, sy1[l] = in.sums.sy1, s11[l] = in.sums.s11;
    product[l] = in.logf.product, log_sum[l] = in.logf.sum, pending[l] = in.logf.pending;
  }
  const V one = splat(1.0), zero = splat(0.0), tolerance = splat(1e-15), overflow = splat(1e150);
  const V shift_v = splat(shift);
  const int real_lanes = (1 << count) - 1;
  int steady = 0;
  const std::size_t n = y.size();
  std::size_t t = f[0]->next;
  for (; t < n && !steady; ++t) {
    const V w0 = wv[0], mw0 = mm * w0;
    const V fl = f_prev + mw0 * w0;
    const V inv_f = one / fl;
    V tw0[R];
    for (int i = 0; i < R; ++i) tw0[i] = phi[i] * w0 + (i + 1 < R ? wv[i + 1] : zero);
    for (int i = 0; i < R; ++i) k[i] = (k[i] * f_prev + tw0[i] * mw0) * inv_f;
    mm = mm + mw0 * mw0 * inv_f_prev;
    V w_max = zero;
    for (int i = 0; i < R; ++i) {
      wv[i] = tw0[i] - k[i] * w0;
      w_max = max_of(w_max, abs_of(wv[i]));
    }
    f_prev = fl;
    inv_f_prev = inv_f;
    // Filter::update with by_f = x * inv_f; LogSum::add past its exact steps.
    const V vy = splat(y[t]) - shift_v - ay[0];
    syy = syy + vy * vy * inv_f;
    product = product * fl;
    bool flush = mask_of(product > overflow) != 0;
    for (int l = 0; l < kLanes; ++l) flush |= ++pending[l] == 16;
    if (flush) {
      for (int l = 0; l < kLanes; ++l) {
        if (pending[l] == 16 || product[l] > 1e150) {
          log_sum[l] += std::log(product[l]);
          product[l] = 1, pending[l] = 0;
        }
      }
    }
    const V a0 = ay[0];
    for (int i = 0; i < R; ++i) ay[i] = phi[i] * a0 + (i + 1 < R ? ay[i + 1] : zero) + k[i] * vy;
    if (ones) {
      const V v1 = one - a1[0];
      sy1 = sy1 + vy * v1 * inv_f;
      s11 = s11 + v1 * v1 * inv_f;
      const V b0 = a1[0];
      for (int i = 0; i < R; ++i) a1[i] = phi[i] * b0 + (i + 1 < R ? a1[i + 1] : zero) + k[i] * v1;
    }
    steady = mask_of(abs_of(mm) * w_max * w_max <= tolerance * max_of(one, fl)) & real_lanes;
  }
  for (std::size_t l = 0; l < count; ++l) {
    Filter<R>& out = *f[l];
    for (int i = 0; i < R; ++i) {
      out.ay[i] = ay[i][l], out.a1[i] = a1[i][l], out.k[i] = k[i][l], out.wv[i] = wv[i][l];
    }
    out.mm = mm[l], out.f_prev = f_prev[l], out.inv_f_prev = inv_f_prev[l];
    out.sums.syy = syy[l], out.sums.sy1 = sy1[l], out.sums.s11 = s11[l];
    out.logf.product = product[l], out.logf.sum = log_sum[l], out.logf.pending = pending[l];
    out.next = t;
    if (steady & (1 << l)) {
      out.steady_gain();
    } else if (t == n) {
      out.phase = Phase::kDone;
    }
  }
}

template <int R>
DRIFTFLOW_AVX2 void steady_kernel(Filter<R>* const* f, std::size_t count, std::span<const double> y,
                                  double shift, bool ones) {
  V phi[R], ay[R], a1[R], k[R], syy, sy1, s11;
  for (int l = 0; l < kLanes; ++l) {
    const Filter<R>& in = *f[static_cast<std::size_t>(l) < count ? l : 0];
    for (int i = 0; i < R; ++i) {
      phi[i][l] = in.phi[i], ay[i][l] = in.ay[i], a1[i][l] = in.a1[i], k[i][l] = in.k[i];
    }
    syy[l] = in.syy, sy1[l] = in.sy1, s11[l] = in.s11;
  }
  const V one = splat(1.0), shift_v = splat(shift);
  const std::size_t n = y.size();
  for (std::size_t t = f[0]->next; t < n; ++t) {
    const V vy = splat(y[t]) - shift_v - ay[0];
    syy = syy + vy * vy;
    const V a0 = ay[0];
    for (int i = 0; i + 1 < R; ++i) ay[i] = phi[i] * a0 + ay[i + 1] + k[i] * vy;
    ay[R - 1] = phi[R - 1] * a0 + k[R - 1] * vy;
    if (ones) {
      const V v1 = one - a1[0];
      sy1 = sy1 + vy * v1;
      s11 = s11 + v1 * v1;
      const V b0 = a1[0];
      for (int i = 0; i + 1 < R; ++i) a1[i] = phi[i] * b0 + a1[i + 1] + k[i] * v1;
      a1[R - 1] = phi[R - 1] * b0 + k[R - 1] * v1;
    }
  }
  for (std::size_t l = 0; l < count; ++l) {
    for (int i = 0; i < R; ++i) f[l]->ay[i] = ay[i][l], f[l]->a1[i] = a1[i][l];
    f[l]->syy = syy[l], f[l]->sy1 = sy1[l], f[l]->s11 = s11[l];
    f[l]->next = n;
    f[l]->phase = Phase::kDone;
  }
}

}  // namespace

// Plain entry points: only pointers and scalars cross into the AVX2 code.
template <int R>
void chandrasekhar_avx2(Filter<R>* const* f, std::size_t count, std::span<const double> y,
                        double shift, bool ones) {
  chandrasekhar_kernel<R>(f, count, y, shift, ones);
}
template <int R>
void steady_avx2(Filter<R>* const* f, std::size_t count, std::span<const double> y, double shift,
                 bool ones) {
  steady_kernel<R>(f, count, y, shift, ones);
}

#else  // no AVX2 kernels on this target: the scalar lanes run

bool have_avx2() { return false; }
template <int R>
void chandrasekhar_avx2(Filter<R>* const*, std::size_t, std::span<const double>, double, bool) {}
template <int R>
void steady_avx2(Filter<R>* const*, std::size_t, std::span<const double>, double, bool) {}

#endif

#define DRIFTFLOW_KERNELS(R)                                                                    \
  template void chandrasekhar_avx2<R>(Filter<R>* const*, std::size_t, std::span<const double>,  \
                                      double, bool);                                            \
  template void steady_avx2<R>(Filter<R>* const*, std::size_t, std::span<const double>, double, \
                               bool);
DRIFTFLOW_KERNELS(1)
DRIFTFLOW_KERNELS(2)
DRIFTFLOW_KERNELS(3)
DRIFTFLOW_KERNELS(4)
DRIFTFLOW_KERNELS(5)
DRIFTFLOW_KERNELS(6)
DRIFTFLOW_KERNELS(7)
DRIFTFLOW_KERNELS(8)
DRIFTFLOW_KERNELS(9)
static_assert(kMaxState == 9, "one instantiation per state dimension");

}  // namespace model_identifier::arma_filter::detail
