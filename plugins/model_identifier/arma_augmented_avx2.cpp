#include <algorithm>

#include "arma_filter_avx2.hpp"
#include "arma_vector_ops.hpp"

namespace model_identifier::arma_filter::detail {

#ifdef DRIFTFLOW_HAVE_AVX2_KERNELS

using namespace vector_ops;

namespace {

// Filter::augmented_step on G vectors, from the first step to the end.
template <int R, int G>
DRIFTFLOW_AVX2 void augmented_kernel(Filter<R>* const* f, std::size_t count,
                                     std::span<const double> y, double shift, bool ones) {
  constexpr int kLanesHere = G * kLanes;
  V closed[G][R], ay[G][R], a1[G][R], k[G][R], hv[G][R], uy[G][R], u1[G][R], syy[G], sy1[G], s11[G];
  for (int l = 0; l < kLanesHere; ++l) {
    const int g = l % G, e = l / G;  // as chandrasekhar_kernel
    const Filter<R>& in = *f[static_cast<std::size_t>(l) < count ? l : 0];
    for (int i = 0; i < R; ++i) {
      closed[g][i][e] = in.closed[i], ay[g][i][e] = in.ay[i], a1[g][i][e] = in.a1[i];
      k[g][i][e] = in.k[i], hv[g][i][e] = in.hv[i], uy[g][i][e] = in.uy[i];
      u1[g][i][e] = in.u1[i];
    }
    syy[g][e] = in.syy, sy1[g][e] = in.sy1, s11[g][e] = in.s11;
  }
  const V one = splat(1.0);
  const std::size_t n = y.size();
  for (std::size_t t = f[0]->next; t < n; ++t) {
    const V yt = splat(y[t] - shift);
    DRIFTFLOW_UNROLL
    for (int g = 0; g < G; ++g) {
      const V vy = yt - ay[g][0];
      syy[g] = syy[g] + vy * vy;
      DRIFTFLOW_UNROLL
      for (int j = 0; j < R; ++j) uy[g][j] = uy[g][j] + hv[g][j] * vy;
      const V a0 = ay[g][0];
      DRIFTFLOW_UNROLL
      for (int i = 0; i + 1 < R; ++i) ay[g][i] = (ay[g][i + 1] + k[g][i] * yt) + closed[g][i] * a0;
      ay[g][R - 1] = k[g][R - 1] * yt + closed[g][R - 1] * a0;
      if (ones) {
        const V v1 = one - a1[g][0];
        sy1[g] = sy1[g] + vy * v1;
        s11[g] = s11[g] + v1 * v1;
        DRIFTFLOW_UNROLL
        for (int j = 0; j < R; ++j) u1[g][j] = u1[g][j] + hv[g][j] * v1;
        const V b0 = a1[g][0];
        DRIFTFLOW_UNROLL
        for (int i = 0; i + 1 < R; ++i) a1[g][i] = (a1[g][i + 1] + k[g][i]) + closed[g][i] * b0;
        a1[g][R - 1] = k[g][R - 1] + closed[g][R - 1] * b0;
      }
      V h0 = hv[g][R - 1] * closed[g][R - 1];
      DRIFTFLOW_UNROLL
      for (int i = R - 2; i >= 0; --i) h0 = h0 + hv[g][i] * closed[g][i];
      DRIFTFLOW_UNROLL
      for (int j = R - 1; j > 0; --j) hv[g][j] = hv[g][j - 1];
      hv[g][0] = h0;
    }
  }
  for (std::size_t l = 0; l < count; ++l) {
    const std::size_t g = l % G, e = l / G;
    for (int i = 0; i < R; ++i) {
      f[l]->ay[i] = ay[g][i][e], f[l]->a1[i] = a1[g][i][e], f[l]->hv[i] = hv[g][i][e];
      f[l]->uy[i] = uy[g][i][e], f[l]->u1[i] = u1[g][i][e];
    }
    f[l]->syy = syy[g][e], f[l]->sy1 = sy1[g][e], f[l]->s11 = s11[g][e];
    f[l]->next = n;
    f[l]->phase = Phase::kDone;
  }
}

}  // namespace

template <int R>
void augmented_avx2(Filter<R>* const* f, std::size_t count, std::span<const double> y, double shift,
                    bool ones) {
  // One vector at a time: the step carries five R-vectors of state (a, a_1,
  // h, u, u_1), and two vectors' worth would not stay in the registers.
  for (std::size_t first = 0; first < count; first += kLanes)
    augmented_kernel<R, 1>(f + first, std::min<std::size_t>(kLanes, count - first), y, shift, ones);
}

#else  // no AVX2 kernels on this target: the scalar steps run

template <int R>
void augmented_avx2(Filter<R>* const*, std::size_t, std::span<const double>, double, bool) {}

#endif

#define DRIFTFLOW_AUGMENTED_KERNELS(R)                                                             \
  template void augmented_avx2<R>(Filter<R>* const*, std::size_t, std::span<const double>, double, \
                                  bool);
DRIFTFLOW_AUGMENTED_KERNELS(1)
DRIFTFLOW_AUGMENTED_KERNELS(2)
DRIFTFLOW_AUGMENTED_KERNELS(3)
DRIFTFLOW_AUGMENTED_KERNELS(4)
DRIFTFLOW_AUGMENTED_KERNELS(5)
DRIFTFLOW_AUGMENTED_KERNELS(6)
DRIFTFLOW_AUGMENTED_KERNELS(7)
DRIFTFLOW_AUGMENTED_KERNELS(8)
DRIFTFLOW_AUGMENTED_KERNELS(9)
static_assert(kMaxState == 9, "one instantiation per state dimension");

}  // namespace model_identifier::arma_filter::detail
