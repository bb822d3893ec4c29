#include "arma_filter.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "arma_filter_avx2.hpp"
#include "arma_filter_step.hpp"
#include "arma_initial_state.hpp"
#include "arma_transform.hpp"

namespace model_identifier::arma_filter {

namespace detail {

Mat companion(const System& s) {
  const int r = s.r;
  Mat t = Mat::Zero(r, r);
  for (int i = 0; i < r; ++i) {
    t(i, 0) = s.phi[i];
    if (i + 1 < r) t(i, i + 1) = 1.0;
  }
  return t;
}

template <class Square>
Square LyapunovSolver::system_of(const System& s) const {
  const int r = r_;
  const int m = r * (r + 1) / 2;
  Square a = Square::Identity(m, m);
  // (T P T')(i, j) = sum of T(i, k) T(j, l) P(k, l) over the nonzeros of
  // rows i and j: T(i, 0) = phi_i and T(i, i + 1) = 1.
  for (int i = 0; i < r; ++i) {
    for (int j = i; j < r; ++j) {
      const int row = unknown(i, j);
      const int col_i[2] = {0, i + 1}, col_j[2] = {0, j + 1};
      const double t_i[2] = {s.phi[i], 1.0}, t_j[2] = {s.phi[j], 1.0};
      for (int u = 0; u < 2; ++u) {
        if (col_i[u] >= r) continue;
        for (int v = 0; v < 2; ++v) {
          if (col_j[v] < r) a(row, unknown(col_i[u], col_j[v])) -= t_i[u] * t_j[v];
        }
      }
    }
  }
  return a;
}

// The one alternative r needs, factored where lu_ keeps it (a prvalue
// all the way): no copy of an LU, the dynamic one being 16 KB.
LyapunovSolver::Lu LyapunovSolver::factor(const System& s) const {
  const auto fixed = [&]<int M>() {
    return Lu(std::in_place_type<FixedLu<M>>, system_of<Eigen::Matrix<double, M, M>>(s));
  };
  switch (r_) {
    case 1:
      return fixed.template operator()<1>();
    case 2:
      return fixed.template operator()<3>();
    case 3:
      return fixed.template operator()<6>();
    case 4:
      return fixed.template operator()<10>();
    default:
      return Lu(std::in_place_type<DynamicLu>, system_of<DynamicLu::MatrixType>(s));
  }
}

LyapunovSolver::LyapunovSolver(const System& s) : r_(s.r), lu_(factor(s)) {}

Mat LyapunovSolver::solve(const Mat& rhs) const {
  const int r = r_;
  using Column = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUnknowns, 1>;
  Column b(r * (r + 1) / 2);
  for (int i = 0; i < r; ++i)
    for (int j = i; j < r; ++j) b[unknown(i, j)] = 0.5 * (rhs(i, j) + rhs(j, i));
  const Column v = std::visit(
      // -> Column: the dynamic destination keeps P_0's bits (above).
      [&](const auto& lu) -> Column {
        constexpr int kUnknowns = std::decay_t<decltype(lu)>::MatrixType::RowsAtCompileTime;
        if constexpr (kUnknowns == Eigen::Dynamic) {
          return lu.solve(b);
        } else {
          return lu.solve(b.template head<kUnknowns>());
        }
      },
      lu_);
  Mat p(r, r);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < r; ++j) p(i, j) = v[unknown(i, j)];
  return p;
}

Mat stationary_covariance(const System& s, const LyapunovSolver& solver) {
  Mat rr(s.r, s.r);
  for (int j = 0; j < s.r; ++j)
    for (int i = 0; i < s.r; ++i) rr(i, j) = s.sel[i] * s.sel[j];
  return solver.solve(rr);
}

bool same_transition(const System& a, const System& b) {
  // Bits, not values: -0.0 and 0.0 build the same system, but only equal
  // bits promise the same LU.
  return a.r == b.r &&
         std::memcmp(a.phi, b.phi, sizeof(double) * static_cast<std::size_t>(a.r)) == 0;
}

}  // namespace detail

namespace {

using detail::Filter;
using detail::LogSum;
using detail::Phase;

std::atomic<bool> vectors_allowed{true};
std::atomic<bool> augmented_allowed{true};

bool vector_kernels() {
  return vectors_allowed.load(std::memory_order_relaxed) && detail::have_avx2();
}

// The Chandrasekhar steps of C lanes, all at the same step, on plain
// arrays (the arithmetic of Filter::chandrasekhar, lane by lane), until a
// lane's gain is steady or the record ends.
template <int R, int C>
void chandrasekhar_lanes(Filter<R>* const* f, std::span<const double> y, double shift, bool ones) {
  double phi[C][R], ay[C][R], a1[C][R], k[C][R], kbar[C][R], wv[C][R], mm[C], f_prev[C],
      inv_f_prev[C];
  Sums sums[C];
  LogSum logf[C];
  for (int l = 0; l < C; ++l) {
    for (int i = 0; i < R; ++i) {
      phi[l][i] = f[l]->phi[i], ay[l][i] = f[l]->ay[i], a1[l][i] = f[l]->a1[i];
      k[l][i] = f[l]->k[i], kbar[l][i] = f[l]->kbar[i], wv[l][i] = f[l]->wv[i];
    }
    mm[l] = f[l]->mm, f_prev[l] = f[l]->f_prev, inv_f_prev[l] = f[l]->inv_f_prev;
    sums[l] = f[l]->sums, logf[l] = f[l]->logf;
  }
  bool steady[C] = {};
  bool any_steady = false;
  const std::size_t n = y.size();
  std::size_t t = f[0]->next;
  for (; t < n && !any_steady; ++t) {
    const double yt = y[t] - shift;
    for (int l = 0; l < C; ++l) {
      const double w0 = wv[l][0], mw0 = mm[l] * w0;
      const double fl = f_prev[l] + mw0 * w0;
      const double inv_f = 1.0 / fl;
      double tw0[R];
      for (int i = 0; i < R; ++i) tw0[i] = phi[l][i] * w0 + (i + 1 < R ? wv[l][i + 1] : 0.0);
      for (int i = 0; i < R; ++i) {
        kbar[l][i] += tw0[i] * mw0;
        k[l][i] = kbar[l][i] * inv_f;
      }
      mm[l] += mw0 * mw0 * inv_f_prev[l];
      for (int i = 0; i < R; ++i) wv[l][i] = tw0[i] - k[l][i] * w0;
      f_prev[l] = fl;
      inv_f_prev[l] = inv_f;
      // Filter::update with by_f = x * inv_f.
      const double vy = yt - ay[l][0];
      sums[l].syy += vy * vy * inv_f;
      logf[l].add(fl, t);
      const double a0 = ay[l][0];
      for (int i = 0; i < R; ++i)
        ay[l][i] = phi[l][i] * a0 + (i + 1 < R ? ay[l][i + 1] : 0.0) + k[l][i] * vy;
      if (ones) {
        const double v1 = 1.0 - a1[l][0];
        sums[l].sy1 += vy * v1 * inv_f;
        sums[l].s11 += v1 * v1 * inv_f;
        const double b0 = a1[l][0];
        for (int i = 0; i < R; ++i)
          a1[l][i] = phi[l][i] * b0 + (i + 1 < R ? a1[l][i + 1] : 0.0) + k[l][i] * v1;
      }
      if (detail::tests_steady(t) && detail::increment_below_rounding(mm[l], wv[l], fl)) {
        steady[l] = true;
        any_steady = true;
      }
    }
  }
  for (int l = 0; l < C; ++l) {
    Filter<R>& out = *f[l];
    for (int i = 0; i < R; ++i) {
      out.ay[i] = ay[l][i], out.a1[i] = a1[l][i], out.k[i] = k[l][i], out.wv[i] = wv[l][i];
      out.kbar[i] = kbar[l][i];
    }
    out.mm = mm[l], out.f_prev = f_prev[l], out.inv_f_prev = inv_f_prev[l];
    out.sums = sums[l], out.logf = logf[l];
    out.next = t;
    if (steady[l]) {
      out.steady_gain();
    } else if (t == n) {
      out.phase = Phase::kDone;
    }
  }
}

// The steady state of C lanes, from the same step on: the loop every long
// record spends most of its samples in, on plain arrays.
template <int R, int C>
void steady_lanes(Filter<R>* const* f, std::span<const double> y, double shift, bool ones) {
  double ay[C][R], a1[C][R], closed[C][R], k[C][R], syy[C], sy1[C], s11[C];
  for (int l = 0; l < C; ++l) {
    for (int i = 0; i < R; ++i) {
      ay[l][i] = f[l]->ay[i], a1[l][i] = f[l]->a1[i], closed[l][i] = f[l]->closed[i];
      k[l][i] = f[l]->k[i];
    }
    syy[l] = f[l]->syy, sy1[l] = f[l]->sy1, s11[l] = f[l]->s11;
  }
  const std::size_t n = y.size();
  for (std::size_t t = f[0]->next; t < n; ++t) {
    const double yt = y[t] - shift;
    for (int l = 0; l < C; ++l) {
      const double vy = yt - ay[l][0];
      syy[l] += vy * vy;
      // Filter::steady_step.
      const double a0 = ay[l][0];
      for (int i = 0; i + 1 < R; ++i) ay[l][i] = (ay[l][i + 1] + k[l][i] * yt) + closed[l][i] * a0;
      ay[l][R - 1] = k[l][R - 1] * yt + closed[l][R - 1] * a0;
      if (ones) {
        const double v1 = 1.0 - a1[l][0];
        sy1[l] += vy * v1;
        s11[l] += v1 * v1;
        const double b0 = a1[l][0];
        for (int i = 0; i + 1 < R; ++i) a1[l][i] = (a1[l][i + 1] + k[l][i]) + closed[l][i] * b0;
        a1[l][R - 1] = k[l][R - 1] + closed[l][R - 1] * b0;
      }
    }
  }
  for (int l = 0; l < C; ++l) {
    for (int i = 0; i < R; ++i) f[l]->ay[i] = ay[l][i], f[l]->a1[i] = a1[l][i];
    f[l]->syy = syy[l], f[l]->sy1 = sy1[l], f[l]->s11 = s11[l];
    f[l]->next = n;
    f[l]->phase = Phase::kDone;
  }
}

// Runs kernel<R, C> on the lanes of `group` in chunks of at most
// kScalarLanes.
constexpr std::size_t kScalarLanes = 4;
template <int R, template <int, int> class Kernel>
void on_chunks(std::span<Filter<R>* const> group, std::span<const double> y, double shift,
               bool ones) {
  for (std::size_t first = 0; first < group.size(); first += kScalarLanes) {
    Filter<R>* const* chunk = group.data() + first;
    switch (std::min(kScalarLanes, group.size() - first)) {
      case 1:
        Kernel<R, 1>::run(chunk, y, shift, ones);
        break;
      case 2:
        Kernel<R, 2>::run(chunk, y, shift, ones);
        break;
      case 3:
        Kernel<R, 3>::run(chunk, y, shift, ones);
        break;
      default:
        Kernel<R, 4>::run(chunk, y, shift, ones);
        break;
    }
  }
}
template <int R, int C>
struct ChandrasekharKernel {
  static void run(Filter<R>* const* f, std::span<const double> y, double shift, bool ones) {
    chandrasekhar_lanes<R, C>(f, y, shift, ones);
  }
};
template <int R, int C>
struct SteadyKernel {
  static void run(Filter<R>* const* f, std::span<const double> y, double shift, bool ones) {
    steady_lanes<R, C>(f, y, shift, ones);
  }
};

// Below this many steps the Chandrasekhar steps cost less than the
// augmented form's products of small matrices at its end (Nile, 100
// samples: 60 % slower without this floor).
constexpr std::size_t kLeastAugmentedSteps = 256;

// Whether the Kalman gain of `s` would still be converging after n more
// steps: an MA root of modulus rho at least rho_0, rho_0^(2 n) = 1e-15
// (the gain's increments shrink as rho^2t, and the Chandrasekhar steps end
// below 1e-15), yet invertible. There the augmented form
// (arma_initial_state.hpp) is exact at about one and a half steady steps,
// where the Chandrasekhar steps would run the whole record at three to
// four. Tested by the partial autocorrelations of theta(z / rho_0) and
// theta(z).
bool gain_outlasts(const System& s, std::size_t n) {
  if (s.noise != 0 || s.r < 2 || n < kLeastAugmentedSteps) return false;
  const double rho0 = std::pow(10.0, -7.5 / static_cast<double>(n));
  double scaled[kMaxState], plain[kMaxState];
  double power = 1;
  for (int j = 1; j < s.r; ++j) {
    power *= rho0;
    plain[j - 1] = -s.sel[j];
    scaled[j - 1] = -s.sel[j] / power;
  }
  const std::size_t q = static_cast<std::size_t>(s.r - 1);
  return !is_stationary(std::span<const double>(scaled, q)) &&
         is_stationary(std::span<const double>(plain, q));
}

// The sums of a filter that ran the augmented form; false where they
// are not to be trusted, and the Chandrasekhar steps then run instead:
// initial_state_terms refused (a V that is not a covariance, an h that
// grew), or the sum of squares the likelihood keeps (with a mean, after
// its GLS correction sy1^2 / s11) lost more than kMostCancelled of the
// digits of the sums it came from.
constexpr double kMostCancelled = 1e-10;
template <int R>
bool finish_augmented(Filter<R>& f, const System& s, std::size_t n, bool ones, Sums& out) {
  double v[R][R];
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < R; ++j) v[i][j] = f.p[i][j] - s.sel[i] * s.sel[j];
  const detail::InitialStateTerms terms =
      detail::initial_state_terms<R>(f.closed, v, f.uy, f.u1, n - f.augmented_from, ones);
  out = f.finish(n, n, nullptr);  // the Riccati steps' sums
  out.logf += terms.logdet;
  out.syy += f.syy - terms.yy;
  out.sy1 += f.sy1 - terms.y1;
  out.s11 += f.s11 - terms.o11;
  if (!std::isfinite(out.logf) || !(out.syy > kMostCancelled * (f.syy + out.syy))) return false;
  if (!ones) return true;
  const double kept = out.syy - out.sy1 * (out.sy1 / out.s11);
  return out.s11 > kMostCancelled * (f.s11 + out.s11) && kept > kMostCancelled * out.syy;
}

// The lanes of f[0..lanes) in `phase` at the earliest step any of them is
// at, into group; their count.
template <int R>
std::size_t furthest_behind(Filter<R>* f, std::size_t lanes, Phase phase, Filter<R>** group) {
  std::size_t at = std::numeric_limits<std::size_t>::max(), count = 0;
  for (std::size_t l = 0; l < lanes; ++l)
    if (f[l].phase == phase) at = std::min(at, f[l].next);
  for (std::size_t l = 0; l < lanes; ++l)
    if (f[l].phase == phase && f[l].next == at) group[count++] = &f[l];
  return count;
}

template <int R>
void run_lanes(const System* systems, std::size_t lanes, std::span<const double> y, double shift,
               bool ones, Sums* out, double* raw, double* fvals, bool may_augment) {
  std::array<Filter<R>, kMaxLanes> filters;
  Filter<R>* f = filters.data();
  const std::size_t n = y.size();
  std::size_t steady_from[kMaxLanes];
  const bool vectors = vector_kernels() && !raw && !fvals;
  // P_0: one LU of the Lyapunov system per transition, shared by
  // consecutive lanes with the same phi (a gradient's probes of the MA
  // coordinates, which come one after the other); the same P_0 to the bit.
  // (Not a std::optional reused across the lanes: GCC clears all of its
  // storage, the 16 KB of the largest LU, on construction.)
  for (std::size_t l = 0; l < lanes;) {
    const detail::LyapunovSolver solver(systems[l]);
    do {
      f[l].start(systems[l], solver, n);
      ++l;
    } while (l < lanes && detail::same_transition(systems[l], systems[l - 1]));
  }
  if (vectors) {
    Filter<R>* all[kMaxLanes];
    for (std::size_t l = 0; l < lanes; ++l) all[l] = &f[l];
    detail::riccati_avx2<R>(all, lanes, y, shift, ones);
  } else {
    for (std::size_t l = 0; l < lanes; ++l)
      if (f[l].phase == Phase::kRiccati) f[l].riccati(y, shift, ones, raw, fvals);
  }
  // Where the gain would not converge within the record, the augmented
  // form instead of the Chandrasekhar steps; the lanes that begin it at one
  // step (they end their Riccati steps at 8, 16, 32 or 64) run together.
  if (may_augment && !raw && !fvals && augmented_allowed.load(std::memory_order_relaxed)) {
    for (std::size_t l = 0; l < lanes; ++l)
      if (f[l].phase == Phase::kChandrasekhar && gain_outlasts(systems[l], n - f[l].next))
        f[l].start_augmented();
    for (;;) {
      Filter<R>* group[kMaxLanes];
      const std::size_t count = furthest_behind(f, lanes, Phase::kAugmented, group);
      if (count == 0) break;
      if (vectors) {
        detail::augmented_avx2<R>(group, count, y, shift, ones);
      } else {
        for (std::size_t g = 0; g < count; ++g)
          while (group[g]->phase == Phase::kAugmented) group[g]->augmented_step(y, shift, ones);
      }
    }
  }
  for (std::size_t l = 0; l < lanes; ++l)
    steady_from[l] = f[l].phase == Phase::kSteady ? f[l].next : n;
  if (raw || fvals) {  // one lane, its innovations asked for: step by step
    while (f[0].phase != Phase::kDone && f[0].next < n) {
      const Phase before = f[0].phase;
      f[0].step(y, shift, ones, raw, fvals);
      if (before == Phase::kChandrasekhar && f[0].phase == Phase::kSteady)
        steady_from[0] = f[0].next;
    }
    out[0] = f[0].finish(n, steady_from[0], fvals);
    return;
  }
  // The lanes in their transient begin it where their Riccati steps ended
  // (at step 8, 16 or 32 where settled, else kRiccatiSteps; a gradient's
  // probes together) and those at one step go on together until one is
  // steady; then the others go on together. (Scalar lanes step four at a
  // time, so those of one four can be ahead of another's: each round takes
  // the lanes furthest behind.)
  for (;;) {
    Filter<R>* group[kMaxLanes];
    const std::size_t count = furthest_behind(f, lanes, Phase::kChandrasekhar, group);
    if (count == 0) break;
    if (vectors) {
      detail::chandrasekhar_avx2<R>(group, count, y, shift, ones);
    } else {
      on_chunks<R, ChandrasekharKernel>(std::span<Filter<R>* const>(group, count), y, shift, ones);
    }
    for (std::size_t g = 0; g < count; ++g)
      if (group[g]->phase == Phase::kSteady) steady_from[group[g] - f] = group[g]->next;
  }
  // The steady lanes, brought one by one to the furthest of them, then
  // together to the end.
  Filter<R>* group[kMaxLanes];
  std::size_t count = 0, furthest = 0;
  for (std::size_t l = 0; l < lanes; ++l) {
    if (f[l].phase != Phase::kSteady || f[l].next >= n) continue;
    group[count++] = &f[l];
    furthest = std::max(furthest, f[l].next);
  }
  for (std::size_t g = 0; g < count; ++g)
    while (group[g]->next < furthest) group[g]->steady_step(y, shift, ones, nullptr);
  if (count > 0 && vectors) {
    detail::steady_avx2<R>(group, count, y, shift, ones);
  } else if (count > 0) {
    on_chunks<R, SteadyKernel>(std::span<Filter<R>* const>(group, count), y, shift, ones);
  }
  System again[kMaxLanes];
  std::size_t again_lane[kMaxLanes], redo = 0;
  for (std::size_t l = 0; l < lanes; ++l) {
    if (!f[l].augmented) {
      out[l] = f[l].finish(n, steady_from[l], fvals);
    } else if (!finish_augmented(f[l], systems[l], n, ones, out[l])) {
      again[redo] = systems[l];
      again_lane[redo++] = l;
    }
  }
  if (redo > 0) {
    Sums redone[kMaxLanes];
    run_lanes<R>(again, redo, y, shift, ones, redone, nullptr, nullptr, false);
    for (std::size_t i = 0; i < redo; ++i) out[again_lane[i]] = redone[i];
  }
}

template <int R>
void run_lanes_of(const System* systems, std::size_t lanes, std::span<const double> y, double shift,
                  bool ones, Sums* out, double* raw, double* fvals) {
  run_lanes<R>(systems, lanes, y, shift, ones, out, raw, fvals, true);
}

using LanesFn = void (*)(const System*, std::size_t, std::span<const double>, double, bool, Sums*,
                         double*, double*);

template <int... Rs>
constexpr auto make_table(std::integer_sequence<int, Rs...>) {
  return std::array<LanesFn, sizeof...(Rs)>{&run_lanes_of<Rs + 1>...};
}
constexpr auto kLanes = make_table(std::make_integer_sequence<int, kMaxState>{});

}  // namespace

void allow_vector_kernels(bool allowed) { vectors_allowed.store(allowed); }
void allow_augmented_form(bool allowed) { augmented_allowed.store(allowed); }

System make_system(std::span<const double> phi, std::span<const double> theta) {
  System s;
  s.r = std::max<int>(static_cast<int>(phi.size()), static_cast<int>(theta.size()) + 1);
  for (std::size_t i = 0; i < phi.size(); ++i) s.phi[i] = phi[i];
  s.sel[0] = 1.0;
  for (std::size_t i = 0; i < theta.size(); ++i) s.sel[i + 1] = theta[i];
  return s;
}

void run_filters(const System* systems, int count, std::span<const double> y, double shift,
                 bool ones, Sums* out, double* raw, double* fvals) {
  kLanes[systems[0].r - 1](systems, static_cast<std::size_t>(count), y, shift, ones, out,
                           count == 1 ? raw : nullptr, count == 1 ? fvals : nullptr);
}

}  // namespace model_identifier::arma_filter
