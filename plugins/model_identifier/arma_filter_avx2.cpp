#include "arma_filter_avx2.hpp"

#include <algorithm>
#include <cmath>

#include "arma_vector_ops.hpp"

namespace model_identifier::arma_filter::detail {

#ifdef DRIFTFLOW_HAVE_AVX2_KERNELS

using namespace vector_ops;

bool have_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}

namespace {

// LogSum::add for four lanes at step t: F into each lane's product, the
// products flushed into their sums of logs where a block ends (all lanes),
// or where one is about to overflow.
DRIFTFLOW_AVX2_INLINE inline void add_log(V& product, V f, std::size_t t, double* log_sum) {
  product = product * f;
  const bool block_end = ends_log_block(t);
  if (block_end || mask_of(product > splat(1e150)) != 0) {
    for (int e = 0; e < kLanes; ++e) {
      if (block_end || product[e] > 1e150) {
        log_sum[e] += std::log(product[e]);
        product[e] = 1;
      }
    }
  }
}

}  // namespace

namespace {

// Filter<R>::riccati for four lanes (lanes past `count` repeat lane 0),
// until a real lane has converged or settled, or all are at kRiccatiSteps
// or the end.
template <int R>
DRIFTFLOW_AVX2 void riccati_kernel(Filter<R>* const* f, std::size_t count,
                                   std::span<const double> y, double shift, bool ones) {
  V phi[R], sel[R], ay[R], a1[R], k[R], wv[R], p[R][R], noise, mm, f_prev, syy, sy1, s11, product;
  double log_sum[kLanes];
  for (int e = 0; e < kLanes; ++e) {
    const Filter<R>& in = *f[static_cast<std::size_t>(e) < count ? e : 0];
    for (int i = 0; i < R; ++i) {
      phi[i][e] = in.phi[i], sel[i][e] = in.sel[i], ay[i][e] = in.ay[i], a1[i][e] = in.a1[i];
      k[i][e] = in.k[i], wv[i][e] = in.wv[i];
      for (int j = 0; j < R; ++j) p[i][j][e] = in.p[i][j];
    }
    noise[e] = in.noise, mm[e] = in.mm, f_prev[e] = in.f_prev;
    syy[e] = in.sums.syy, sy1[e] = in.sums.sy1, s11[e] = in.sums.s11, log_sum[e] = in.logf.sum;
    product[e] = in.logf.product;
  }
  const V one = splat(1.0), zero = splat(0.0), minus_one = splat(-1.0), tolerance = splat(1e-15);
  const V shift_v = splat(shift);
  const int real = (1 << count) - 1;
  const std::size_t n = y.size();
  std::size_t t = f[0]->next;
  int steady = 0, settled = 0;
  while (t < n && !steady && !settled && t < kRiccatiSteps) {
    const V fv = p[0][0] + noise;
    V m[R];
    DRIFTFLOW_UNROLL
    for (int i = 0; i < R; ++i) m[i] = p[i][0];
    DRIFTFLOW_UNROLL
    for (int i = 0; i < R; ++i) k[i] = (phi[i] * m[0] + (i + 1 < R ? m[i + 1] : zero)) / fv;
    if (t == 0) {
      DRIFTFLOW_UNROLL
      for (int i = 0; i < R; ++i) wv[i] = k[i] * fv;
      mm = minus_one / fv;
    } else {
      const V w0 = wv[0];
      mm = mm + mm * mm * w0 * w0 / f_prev;
      DRIFTFLOW_UNROLL
      for (int i = 0; i < R; ++i) wv[i] = phi[i] * w0 + (i + 1 < R ? wv[i + 1] : zero) - k[i] * w0;
    }
    f_prev = fv;
    // Filter::update with by_f = x / f.
    const V vy = splat(y[t]) - shift_v - ay[0];
    syy = syy + vy * vy / fv;
    add_log(product, fv, t, log_sum);
    const V a0 = ay[0];
    DRIFTFLOW_UNROLL
    for (int i = 0; i < R; ++i) ay[i] = phi[i] * a0 + (i + 1 < R ? ay[i + 1] : zero) + k[i] * vy;
    if (ones) {
      const V v1 = one - a1[0];
      sy1 = sy1 + vy * v1 / fv;
      s11 = s11 + v1 * v1 / fv;
      const V b0 = a1[0];
      DRIFTFLOW_UNROLL
      for (int i = 0; i < R; ++i) a1[i] = phi[i] * b0 + (i + 1 < R ? a1[i + 1] : zero) + k[i] * v1;
    }
    // The upper triangles of Filter::riccati.
    V w[R][R], tw[R][R], mf[R];
    DRIFTFLOW_UNROLL
    for (int j = 0; j < R; ++j) mf[j] = m[j] / fv;
    DRIFTFLOW_UNROLL
    for (int i = 0; i < R; ++i)
      for (int j = i; j < R; ++j) w[i][j] = p[i][j] - m[i] * mf[j];
    DRIFTFLOW_UNROLL
    for (int i = 0; i < R; ++i) {
      tw[i][0] = phi[i] * w[0][0] + (i + 1 < R ? w[0][i + 1] : zero);
      DRIFTFLOW_UNROLL
      for (int j = i + 1; j < R; ++j) tw[i][j] = phi[i] * w[0][j] + w[i + 1][j];
    }
    V change = zero, scale = one;
    DRIFTFLOW_UNROLL
    for (int i = 0; i < R; ++i) {
      DRIFTFLOW_UNROLL
      for (int j = i; j < R; ++j) {
        const V v = tw[i][0] * phi[j] + (j + 1 < R ? tw[i][j + 1] : zero) + sel[i] * sel[j];
        change = max_of(change, abs_of(v - p[i][j]));
        scale = max_of(scale, abs_of(v));
        p[i][j] = p[j][i] = v;
      }
    }
    ++t;
    steady = mask_of(change <= tolerance * scale) & real;
    if (settle_point(t)) settled = mask_of(change <= splat(kSettled) * scale) & real;
  }
  for (std::size_t e = 0; e < count; ++e) {
    Filter<R>& out = *f[e];
    for (int i = 0; i < R; ++i) {
      out.ay[i] = ay[i][e], out.a1[i] = a1[i][e], out.k[i] = k[i][e], out.wv[i] = wv[i][e];
      for (int j = 0; j < R; ++j) out.p[i][j] = p[i][j][e];
    }
    out.mm = mm[e], out.f_prev = f_prev[e];
    out.sums.syy = syy[e], out.sums.sy1 = sy1[e], out.sums.s11 = s11[e];
    out.logf.sum = log_sum[e], out.logf.product = product[e];
    out.next = t;
    out.end_riccati((steady >> e) & 1, (settled >> e) & 1, n);
  }
}

// G vectors of four lanes each, stepped together: one vector's chain of
// dependent operations (a division on it) leaves the core idle, G of them
// overlap. Lane l is element l / G of vector l % G, so that a few lanes
// are spread over the G chains; lanes past `count` repeat lane 0.
// log_sum is by slot (vector g, element e at g * 4 + e).
template <int R, int G>
DRIFTFLOW_AVX2 void chandrasekhar_kernel(Filter<R>* const* f, std::size_t count,
                                         std::span<const double> y, double shift, bool ones) {
  constexpr int kLanesHere = G * kLanes;
  V phi[G][R], ay[G][R], a1[G][R], k[G][R], kbar[G][R], wv[G][R];
  V mm[G], f_prev[G], inv_f_prev[G], syy[G], sy1[G], s11[G], product[G];
  double log_sum[kLanesHere];
  for (int l = 0; l < kLanesHere; ++l) {
    const int g = l % G, e = l / G;
    const Filter<R>& in = *f[static_cast<std::size_t>(l) < count ? l : 0];
    for (int i = 0; i < R; ++i) {
      phi[g][i][e] = in.phi[i], ay[g][i][e] = in.ay[i], a1[g][i][e] = in.a1[i];
      k[g][i][e] = in.k[i], kbar[g][i][e] = in.kbar[i], wv[g][i][e] = in.wv[i];
    }
    mm[g][e] = in.mm, f_prev[g][e] = in.f_prev, inv_f_prev[g][e] = in.inv_f_prev;
    syy[g][e] = in.sums.syy, sy1[g][e] = in.sums.sy1, s11[g][e] = in.sums.s11;
    product[g][e] = in.logf.product, log_sum[g * kLanes + e] = in.logf.sum;
  }
  const V one = splat(1.0), zero = splat(0.0), tolerance = splat(1e-15);
  int real[G];
  for (int g = 0; g < G; ++g) {
    const int here = std::clamp((static_cast<int>(count) - g + G - 1) / G, 0, kLanes);
    real[g] = (1 << here) - 1;
  }
  int steady[G] = {};
  bool any_steady = false;
  const std::size_t n = y.size();
  std::size_t t = f[0]->next;
  for (; t < n && !any_steady; ++t) {
    const V yt = splat(y[t] - shift);
    DRIFTFLOW_UNROLL
    for (int g = 0; g < G; ++g) {
      const V w0 = wv[g][0], mw0 = mm[g] * w0;
      const V fl = f_prev[g] + mw0 * w0;
      const V inv_f = one / fl;
      V tw0[R];
      DRIFTFLOW_UNROLL
      for (int i = 0; i < R; ++i) tw0[i] = phi[g][i] * w0 + (i + 1 < R ? wv[g][i + 1] : zero);
      DRIFTFLOW_UNROLL
      for (int i = 0; i < R; ++i) {
        kbar[g][i] = kbar[g][i] + tw0[i] * mw0;
        k[g][i] = kbar[g][i] * inv_f;
      }
      mm[g] = mm[g] + mw0 * mw0 * inv_f_prev[g];
      DRIFTFLOW_UNROLL
      for (int i = 0; i < R; ++i) wv[g][i] = tw0[i] - k[g][i] * w0;
      f_prev[g] = fl;
      inv_f_prev[g] = inv_f;
      // Filter::update with by_f = x * inv_f.
      const V vy = yt - ay[g][0];
      syy[g] = syy[g] + vy * vy * inv_f;
      add_log(product[g], fl, t, log_sum + g * kLanes);
      const V a0 = ay[g][0];
      DRIFTFLOW_UNROLL
      for (int i = 0; i < R; ++i)
        ay[g][i] = phi[g][i] * a0 + (i + 1 < R ? ay[g][i + 1] : zero) + k[g][i] * vy;
      if (ones) {
        const V v1 = one - a1[g][0];
        sy1[g] = sy1[g] + vy * v1 * inv_f;
        s11[g] = s11[g] + v1 * v1 * inv_f;
        const V b0 = a1[g][0];
        DRIFTFLOW_UNROLL
        for (int i = 0; i < R; ++i)
          a1[g][i] = phi[g][i] * b0 + (i + 1 < R ? a1[g][i + 1] : zero) + k[g][i] * v1;
      }
      if (tests_steady(t)) {
        V w_max = zero;
        DRIFTFLOW_UNROLL
        for (int i = 0; i < R; ++i) w_max = max_of(w_max, abs_of(wv[g][i]));
        steady[g] = mask_of(abs_of(mm[g]) * w_max * w_max <= tolerance * max_of(one, fl)) & real[g];
        any_steady |= steady[g] != 0;
      }
    }
  }
  for (std::size_t l = 0; l < count; ++l) {
    const std::size_t g = l % G, e = l / G;
    Filter<R>& out = *f[l];
    for (int i = 0; i < R; ++i) {
      out.ay[i] = ay[g][i][e], out.a1[i] = a1[g][i][e], out.k[i] = k[g][i][e];
      out.kbar[i] = kbar[g][i][e], out.wv[i] = wv[g][i][e];
    }
    out.mm = mm[g][e], out.f_prev = f_prev[g][e], out.inv_f_prev = inv_f_prev[g][e];
    out.sums.syy = syy[g][e], out.sums.sy1 = sy1[g][e], out.sums.s11 = s11[g][e];
    out.logf.product = product[g][e], out.logf.sum = log_sum[g * kLanes + e];
    out.next = t;
    if (steady[g] & (1 << e)) {
      out.steady_gain();
    } else if (t == n) {
      out.phase = Phase::kDone;
    }
  }
}

// One steady step of G vectors at y_t - shift = yt (Filter::steady_step).
// kOnes: with the series of ones; kOnesFixed: its state a1 is at a fixed
// point of the step, so its innovation is the constant v1 and a1 is not
// stepped.
template <int R, int G, bool kOnes, bool kOnesFixed>
DRIFTFLOW_AVX2_INLINE inline void steady_vectors(const V (&closed)[G][R], const V (&k)[G][R],
                                                 V (&ay)[G][R], V (&a1)[G][R], V (&syy)[G],
                                                 V (&sy1)[G], V (&s11)[G], const V (&v1)[G], V yt) {
  const V one = splat(1.0);
  DRIFTFLOW_UNROLL
  for (int g = 0; g < G; ++g) {
    const V vy = yt - ay[g][0];
    syy[g] = syy[g] + vy * vy;
    const V a0 = ay[g][0];
    DRIFTFLOW_UNROLL
    for (int i = 0; i + 1 < R; ++i) ay[g][i] = (ay[g][i + 1] + k[g][i] * yt) + closed[g][i] * a0;
    ay[g][R - 1] = k[g][R - 1] * yt + closed[g][R - 1] * a0;
    if constexpr (kOnes) {
      const V v1_here = kOnesFixed ? v1[g] : one - a1[g][0];
      sy1[g] = sy1[g] + vy * v1_here;
      s11[g] = s11[g] + v1_here * v1_here;
      if constexpr (!kOnesFixed) {
        const V b0 = a1[g][0];
        DRIFTFLOW_UNROLL
        for (int i = 0; i + 1 < R; ++i) a1[g][i] = (a1[g][i + 1] + k[g][i]) + closed[g][i] * b0;
        a1[g][R - 1] = k[g][R - 1] + closed[g][R - 1] * b0;
      }
    }
  }
}

// Whether every lane's a1 is the same, bit for bit, as `before`.
template <int R, int G>
DRIFTFLOW_AVX2_INLINE inline bool unchanged(const V (&a1)[G][R], const V (&before)[G][R]) {
  int same = 0xf;
  DRIFTFLOW_UNROLL
  for (int g = 0; g < G; ++g) {
    DRIFTFLOW_UNROLL
    for (int i = 0; i < R; ++i) same &= mask_of((Bits)a1[g][i] == (Bits)before[g][i]);
  }
  return same == 0xf;
}

// Every 64th step of the series of ones, whether its state stopped moving.
constexpr bool tests_ones_fixed(std::size_t t) { return (t & 63) == 63; }

template <int R, int G>
DRIFTFLOW_AVX2 void steady_kernel(Filter<R>* const* f, std::size_t count, std::span<const double> y,
                                  double shift, bool ones) {
  constexpr int kLanesHere = G * kLanes;
  V closed[G][R], ay[G][R], a1[G][R], k[G][R], syy[G], sy1[G], s11[G], v1[G] = {};
  for (int l = 0; l < kLanesHere; ++l) {
    const int g = l % G, e = l / G;  // as chandrasekhar_kernel
    const Filter<R>& in = *f[static_cast<std::size_t>(l) < count ? l : 0];
    for (int i = 0; i < R; ++i) {
      closed[g][i][e] = in.closed[i], ay[g][i][e] = in.ay[i], a1[g][i][e] = in.a1[i];
      k[g][i][e] = in.k[i];
    }
    syy[g][e] = in.syy, sy1[g][e] = in.sy1, s11[g][e] = in.s11;
  }
  const std::size_t n = y.size();
  std::size_t t = f[0]->next;
  if (!ones) {
    for (; t < n; ++t)
      steady_vectors<R, G, false, false>(closed, k, ay, a1, syy, sy1, s11, v1, splat(y[t] - shift));
  } else {
    // The series of ones is constant, so its state a1 converges to a fixed
    // point of the step (at the rate of the MA roots). Once a step leaves
    // a1 as it was, to the bit, every later step would too: v1 is then a
    // constant and a1 is no longer stepped, a third less work in a step
    // with a mean and the same sums to the bit.
    bool fixed = false;
    for (; t < n && !fixed; ++t) {
      const bool test = tests_ones_fixed(t);
      V before[G][R];
      if (test) {
        DRIFTFLOW_UNROLL
        for (int g = 0; g < G; ++g) {
          DRIFTFLOW_UNROLL
          for (int i = 0; i < R; ++i) before[g][i] = a1[g][i];
        }
      }
      steady_vectors<R, G, true, false>(closed, k, ay, a1, syy, sy1, s11, v1, splat(y[t] - shift));
      if (test) fixed = unchanged<R, G>(a1, before);
    }
    for (int g = 0; g < G; ++g) v1[g] = splat(1.0) - a1[g][0];
    for (; t < n; ++t)
      steady_vectors<R, G, true, true>(closed, k, ay, a1, syy, sy1, s11, v1, splat(y[t] - shift));
  }
  for (std::size_t l = 0; l < count; ++l) {
    const std::size_t g = l % G, e = l / G;
    for (int i = 0; i < R; ++i) f[l]->ay[i] = ay[g][i][e], f[l]->a1[i] = a1[g][i][e];
    f[l]->syy = syy[g][e], f[l]->sy1 = sy1[g][e], f[l]->s11 = s11[g][e];
    f[l]->next = n;
    f[l]->phase = Phase::kDone;
  }
}

}  // namespace

// Plain entry points: only pointers and scalars cross into the AVX2 code.
template <int R>
void riccati_avx2(Filter<R>* const* f, std::size_t count, std::span<const double> y, double shift,
                  bool ones) {
  // Four at a time; the lanes of four stay at one step, so those left in
  // their Riccati steps after a kernel go on together.
  for (std::size_t first = 0; first < count; first += kLanes) {
    const std::size_t here = std::min<std::size_t>(kLanes, count - first);
    for (;;) {
      Filter<R>* group[kLanes];
      std::size_t left = 0;
      for (std::size_t l = first; l < first + here; ++l)
        if (f[l]->phase == Phase::kRiccati) group[left++] = f[l];
      if (left == 0) break;
      if (left == 1) {
        group[0]->riccati(y, shift, ones, nullptr, nullptr);
      } else {
        riccati_kernel<R>(group, left, y, shift, ones);
      }
    }
  }
}
template <int R>
void chandrasekhar_avx2(Filter<R>* const* f, std::size_t count, std::span<const double> y,
                        double shift, bool ones) {
  // Up to four lanes in one vector: the division and the longer step of
  // the recursions keep two vectors' worth of work waiting on the ports.
  if (count <= 4) {
    chandrasekhar_kernel<R, 1>(f, count, y, shift, ones);
  } else if (count <= 8) {
    chandrasekhar_kernel<R, 2>(f, count, y, shift, ones);
  } else {
    chandrasekhar_kernel<R, 3>(f, count, y, shift, ones);
  }
}
template <int R>
void steady_avx2(Filter<R>* const* f, std::size_t count, std::span<const double> y, double shift,
                 bool ones) {
  // Two vectors from two lanes on: a steady step is short, and its chain
  // (a product and a sum) leaves room for a second one beside it.
  if (count == 1) {
    steady_kernel<R, 1>(f, count, y, shift, ones);
  } else if (count <= 8) {
    steady_kernel<R, 2>(f, count, y, shift, ones);
  } else {
    steady_kernel<R, 3>(f, count, y, shift, ones);
  }
}

#else  // no AVX2 kernels on this target: the scalar lanes run

bool have_avx2() { return false; }
template <int R>
void riccati_avx2(Filter<R>* const*, std::size_t, std::span<const double>, double, bool) {}
template <int R>
void chandrasekhar_avx2(Filter<R>* const*, std::size_t, std::span<const double>, double, bool) {}
template <int R>
void steady_avx2(Filter<R>* const*, std::size_t, std::span<const double>, double, bool) {}

#endif

#define DRIFTFLOW_KERNELS(R)                                                                     \
  template void riccati_avx2<R>(Filter<R>* const*, std::size_t, std::span<const double>, double, \
                                bool);                                                           \
  template void chandrasekhar_avx2<R>(Filter<R>* const*, std::size_t, std::span<const double>,   \
                                      double, bool);                                             \
  template void steady_avx2<R>(Filter<R>* const*, std::size_t, std::span<const double>, double,  \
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
