#pragma once
// One parameter point's Kalman filter of the ARMA state-space form, step by
// step (internal to arma_filter.cpp and its vector kernels): the Riccati
// steps from the stationary covariance, the Chandrasekhar steps while the
// gain has not converged, the steady state after; or, after the Riccati
// steps, where the gain would not converge within the record, the
// augmented form (arma_initial_state.hpp). The lanes of
// arma_filter.cpp and arma_filter_avx2.cpp run the same arithmetic on
// several points at once.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <utility>
#include <variant>

#include "arma_filter.hpp"
#include "dual.hpp"

namespace model_identifier::arma_filter::detail {

using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxState, kMaxState>;

// The companion transition T of `s`.
Mat companion(const System& s);

// Solves P = T P T' + Q for P with Q symmetric (every Q here is: R R' and
// the right-hand sides of its derivatives). The unknowns are P's upper
// triangle, r (r + 1) / 2 of them instead of vec(P)'s r^2, and each row of
// the system has at most four entries besides its one, since the companion
// T has two nonzeros per row: for ARMA(3,3) (r = 4) a 10 x 10 LU instead of
// 16 x 16, a quarter of the work. One LU for every Q. On the stack, at
// most 45 x 45: no allocation per likelihood evaluation.
class LyapunovSolver {
 public:
  explicit LyapunovSolver(const System& s);
  Mat solve(const Mat& q) const;

 private:
  static constexpr int kMaxUnknowns = kMaxState * (kMaxState + 1) / 2;
  // The unknown of P(i, j) = P(j, i): the upper triangle row by row.
  int unknown(int i, int j) const {
    if (i > j) std::swap(i, j);
    return i * r_ - i * (i - 1) / 2 + (j - i);
  }
  // The LU at a size known to the compiler for the states of the default
  // grid (r <= 4: 1, 3, 6 or 10 unknowns), where Eigen's loops over a
  // dynamic size cost more than their arithmetic. solve() solves into a
  // vector of dynamic size: into a fixed one of at most 8, Eigen unrolls
  // the triangular solves, which then sum in another order, and P_0 would
  // move by rounding.
  template <int M>
  using FixedLu = Eigen::PartialPivLU<Eigen::Matrix<double, M, M>>;
  using DynamicLu = Eigen::PartialPivLU<
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUnknowns, kMaxUnknowns>>;
  using Lu = std::variant<FixedLu<1>, FixedLu<3>, FixedLu<6>, FixedLu<10>, DynamicLu>;
  // I - (T (x) T) on the upper triangle, m x m.
  template <class Square>
  Square system_of(const System& s) const;
  Lu factor(const System& s) const;
  int r_;
  Lu lu_;
};

// Unconditional state covariance, P = T P T' + R R', with a solver made
// for s's transition (which depends on phi only: the probes of a gradient
// that move theta share it).
Mat stationary_covariance(const System& s, const LyapunovSolver& solver);
// Whether a and b have the same transition T, to the bit.
bool same_transition(const System& a, const System& b);

// Riccati steps before the Chandrasekhar recursions take over (models that
// converge sooner, pure AR among them, never leave them). Fewer would be
// cheaper on short records, but the recursions started from an
// ill-conditioned P_0 (several AR roots near the unit circle) drift: with
// two Riccati steps an AR(3) with a triple root at 0.99 is 5e-3 off the
// companion-form density, with 64 within 1e-5.
constexpr std::size_t kRiccatiSteps = 64;
// ... except where the transient is over sooner: at step 8, 16 or 32 a
// filter whose last Riccati step changed P by at most kSettled of its
// scale goes on with the recursions (the drift grows with the size of the
// increments they start from). On fixed steps, so that the probes of one
// gradient, which settle together, stay in one vector.
constexpr double kSettled = 1e-5;
constexpr bool settle_point(std::size_t step) { return step == 8 || step == 16 || step == 32; }

// Sum of log F_t: one log per block of 64 products, the blocks ending at
// the same steps t (t % 64 == 63) in every filter, so that the lanes of a
// vector flush together and need no count of their own. F_t >= 1 (P_t >=
// R R', R_0 = 1), so a product never underflows; it is flushed once above
// 1e150, before it could overflow (an F_t above 1e158 would need a
// variance no stationary model of the transform's domain reaches).
// Of doubles or of dual numbers (S).
constexpr bool ends_log_block(std::size_t t) { return (t & 63) == 63; }
template <class S>
struct LogSumOf {
  S sum = 0, product = 1;
  void add(const S& f, std::size_t t) {
    product *= f;
    if (ends_log_block(t) || value(product) > 1e150) flush();
  }
  void flush() {
    using std::log;
    sum += log(product);
    product = 1;
  }
};
// The Chandrasekhar steps test whether the gain is steady at every 8th
// step only: the test (the largest element of W) costs a sixth of a step.
constexpr bool tests_steady(std::size_t t) { return (t & 7) == 7; }
using LogSum = LogSumOf<double>;

inline double magnitude(double x) { return std::abs(x); }
inline double magnitude(const Dual& x) { return std::abs(x.v); }

// Whether the next increment of P, M W W' (M = mm, W = wv), is below
// rounding of F: the Chandrasekhar steps' switch to the steady state.
template <int R, class S>
bool increment_below_rounding(const S& mm, const S (&wv)[R], const S& f) {
  double w_max = 0;
  for (int i = 0; i < R; ++i) w_max = std::max(w_max, magnitude(wv[i]));
  return magnitude(mm) * w_max * w_max <= 1e-15 * std::max(1.0, value(f));
}

// kAugmented: after the Riccati steps, the innovations recursion of a known
// state, the state's remaining uncertainty integrated out at the end
// (arma_initial_state.hpp).
enum class Phase { kRiccati, kChandrasekhar, kSteady, kAugmented, kDone };

// One point's filter. R, the state dimension, is fixed so that the
// covariance step (the cost of the transient, which on near-non-invertible
// models lasts the whole record) is unrolled. S is double, or Dual for the
// filter that also carries the derivatives (arma_tangent_filter.hpp): the
// same steps, with every decision (convergence, the switch of phase) taken
// on the values.
template <int R, class S = double>
struct Filter {
  // Set by init(): a batch holds kMaxLanes filters and uses a few, so
  // construction does nothing.
  S phi[R], sel[R];
  double noise;
  S ay[R], a1[R], k[R];
  // Chandrasekhar factors of the covariance increment, P_{t+1} - P_t =
  // M_t W_t W_t' (rank one: P_1 - P_0 = -L_0 L_0' / F_0 for the stationary
  // P_0), kept alongside the Riccati steps for the switch:
  //   M_t = M_{t-1} + M_{t-1}^2 W_{t-1,0}^2 / F_{t-1},  W_t = T W_{t-1} - K_t W_{t-1,0}.
  S wv[R], mm, f_prev, inv_f_prev;
  // K_t F_t (= T P_t Z'), carried by the Chandrasekhar steps: K_t is then
  // one product with 1 / F_t away.
  S kbar[R];
  S p[R][R];  // the state covariance of the Riccati steps
  SumsOf<S> sums;
  LogSumOf<S> logf;
  Phase phase;
  std::size_t next;  // the next step to run
  // Steady state: F and K fixed, each step O(r); the sums of the steady
  // steps are kept apart and divided by F once at the end. closed is the
  // first column of T - K Z: a steady step is a_{t+1} = (T - K Z) a_t +
  // K y_t, whose chain from a_t to a_{t+1} is a product and a sum (of
  // a_{t,i+1} + K_i y_t, known beforehand), where T a_t + K v_t with v_t
  // = y_t - a_{t,0} has three operations on it.
  S f_steady, syy, sy1, s11;
  S closed[R];
  // The augmented form (start_augmented), from step augmented_from on:
  // h_t = Z C^(t - augmented_from) (C = T - K Z) and u = sum of h_t' v_t
  // for the series and for the series of ones; the sums v'v of both run in
  // syy, sy1 and s11.
  S hv[R], uy[R], u1[R];
  bool augmented;
  std::size_t augmented_from;

  // `s`: a System, or a TangentSystem for S = Dual.
  template <class Sys>
  void init(const Sys& s) {
    for (int i = 0; i < R; ++i) {
      phi[i] = s.phi[i], sel[i] = s.sel[i];
      ay[i] = a1[i] = k[i] = wv[i] = kbar[i] = 0;
    }
    noise = s.noise;
    mm = f_prev = inv_f_prev = 0;
    sums = SumsOf<S>{};
    logf = LogSumOf<S>{};
    phase = Phase::kDone;
    next = 0;
    f_steady = syy = sy1 = s11 = 0;
    augmented = false;
    augmented_from = 0;
  }

  // The measurement update at a step with innovation variance f, shared by
  // the Riccati and the Chandrasekhar steps; `by_f` divides by f the way
  // each step does (a division, or a product with 1/f).
  template <class ByF>
  void update(std::span<const double> y, std::size_t step, double shift, bool ones, const S& f,
              ByF by_f, double* raw, double* fvals) {
    const S vy = y[step] - shift - ay[0];
    sums.syy += by_f(vy * vy);
    logf.add(f, step);
    if (raw) raw[step] = value(vy);
    if (fvals) fvals[step] = value(f);
    const S a0 = ay[0];
    for (int i = 0; i < R; ++i) ay[i] = phi[i] * a0 + (i + 1 < R ? ay[i + 1] : S(0.0)) + k[i] * vy;
    if (ones) {
      const S v1 = 1.0 - a1[0];
      sums.sy1 += by_f(vy * v1);
      sums.s11 += by_f(v1 * v1);
      const S b0 = a1[0];
      for (int i = 0; i < R; ++i)
        a1[i] = phi[i] * b0 + (i + 1 < R ? a1[i + 1] : S(0.0)) + k[i] * v1;
    }
  }

  // The stationary P_0: the Riccati steps start here.
  void start(const System& s, const LyapunovSolver& solver, std::size_t n) {
    init(s);
    const Mat p0 = stationary_covariance(s, solver);
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < R; ++j) p[i][j] = p0(i, j);
    phase = n > 0 ? Phase::kRiccati : Phase::kDone;
  }

  // The same from a given P_0 (with its derivatives, for S = Dual).
  template <class Sys>
  void start(const Sys& s, const S (&p0)[R][R], std::size_t n) {
    init(s);
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < R; ++j) p[i][j] = p0[i][j];
    phase = n > 0 ? Phase::kRiccati : Phase::kDone;
  }

  // The Riccati steps, P <- T (P - m m' / F) T' + R R', from `next` until P
  // has converged or settled (kSettled), or kRiccatiSteps, or the end.
  // Divisions by F, not products with 1/F: without measurement noise F =
  // P00, and P00 - P00 (P00 / F) is then 0 as in exact arithmetic (P00 / F
  // is 1), where P00 P00 (1/F) leaves a residue of an ulp of P00; near a
  // unit root (P00 ~ 1e8) that roughened the likelihood enough for central
  // differences to stall (9 candidates of the nine benchmark series not
  // converged instead of 4).
  void riccati(std::span<const double> y, double shift, bool ones, double* raw, double* fvals) {
    S w[R][R], tw[R][R], m[R], mf[R];
    const std::size_t n = y.size();
    std::size_t t = next;
    bool steady = false, settled = false;
    while (t < n && !steady && !settled && t < kRiccatiSteps) {
      const S f = p[0][0] + noise;
      for (int i = 0; i < R; ++i) m[i] = p[i][0];
      for (int i = 0; i < R; ++i) k[i] = (phi[i] * m[0] + (i + 1 < R ? m[i + 1] : S(0.0))) / f;
      if (t == 0) {
        for (int i = 0; i < R; ++i) wv[i] = k[i] * f;
        mm = -1.0 / f;
      } else {
        const S w0 = wv[0];
        mm += mm * mm * w0 * w0 / f_prev;
        for (int i = 0; i < R; ++i)
          wv[i] = phi[i] * w0 + (i + 1 < R ? wv[i + 1] : S(0.0)) - k[i] * w0;
      }
      f_prev = f;
      update(
          y, t, shift, ones, f, [&f](const S& x) { return x / f; }, raw, fvals);
      // W = P - m m' / F and the new P = T W T' + R R' are symmetric:
      // their upper triangles (j >= i), and of T W the entries they read.
      for (int j = 0; j < R; ++j) mf[j] = m[j] / f;
      for (int i = 0; i < R; ++i)
        for (int j = i; j < R; ++j) w[i][j] = p[i][j] - m[i] * mf[j];
      for (int i = 0; i < R; ++i) {
        tw[i][0] = phi[i] * w[0][0] + (i + 1 < R ? w[0][i + 1] : S(0.0));
        for (int j = i + 1; j < R; ++j) tw[i][j] = phi[i] * w[0][j] + w[i + 1][j];
      }
      double change = 0, scale = 1.0;
      for (int i = 0; i < R; ++i) {
        for (int j = i; j < R; ++j) {
          const S v = tw[i][0] * phi[j] + (j + 1 < R ? tw[i][j + 1] : S(0.0)) + sel[i] * sel[j];
          change = std::max(change, magnitude(v - p[i][j]));
          scale = std::max(scale, magnitude(v));
          p[i][j] = p[j][i] = v;
        }
      }
      ++t;
      steady = change <= 1e-15 * scale;
      settled = settle_point(t) && change <= kSettled * scale;
    }
    next = t;
    end_riccati(steady, settled, n);
  }

  // After the Riccati step before `next`: steady, or on to the Chandrasekhar
  // recursions (settled, or at kRiccatiSteps), or still Riccati.
  void end_riccati(bool steady, bool settled, std::size_t n) {
    if (steady) {
      f_steady = p[0][0] + noise;
      for (int i = 0; i < R; ++i)
        k[i] = (phi[i] * p[0][0] + (i + 1 < R ? p[i + 1][0] : S(0.0))) / f_steady;
      close_loop();
      phase = next < n ? Phase::kSteady : Phase::kDone;
    } else if (next >= n || next >= kRiccatiSteps || settled) {
      // Settled, or not converged after kRiccatiSteps (an MA root near the
      // unit circle, where convergence is geometric at |root|^-2 and can
      // outlast the record): the Chandrasekhar recursions carry F_t and K_t
      // on in O(r) per step instead of the O(r^2) Riccati step.
      inv_f_prev = 1.0 / f_prev;
      for (int i = 0; i < R; ++i) kbar[i] = k[i] * f_prev;
      phase = next < n ? Phase::kChandrasekhar : Phase::kDone;
    }
  }

  // One Chandrasekhar step at t == next; switches to the steady state once
  // the next increment of P (M W W') is below rounding, tested at every
  // 8th step (tests_steady).
  void chandrasekhar(std::span<const double> y, double shift, bool ones, double* raw,
                     double* fvals) {
    const std::size_t t = next;
    const S w0 = wv[0], mw0 = mm * w0;
    const S f = f_prev + mw0 * w0;
    const S inv_f = 1.0 / f;
    S tw0[R];
    for (int i = 0; i < R; ++i) tw0[i] = phi[i] * w0 + (i + 1 < R ? wv[i + 1] : S(0.0));
    for (int i = 0; i < R; ++i) {
      kbar[i] += tw0[i] * mw0;
      k[i] = kbar[i] * inv_f;
    }
    mm += mw0 * mw0 * inv_f_prev;  // no division on the step-to-step chain
    for (int i = 0; i < R; ++i) wv[i] = tw0[i] - k[i] * w0;
    f_prev = f;
    inv_f_prev = inv_f;
    update(
        y, t, shift, ones, f, [&inv_f](const S& x) { return x * inv_f; }, raw, fvals);
    next = t + 1;
    if (tests_steady(t) && increment_below_rounding(mm, wv, f)) steady_gain();
    if (next == y.size() && phase == Phase::kChandrasekhar) phase = Phase::kDone;
  }

  // The gain is steady: the next step's F and K, which the steady state
  // keeps.
  void steady_gain() {
    const S w1 = wv[0], mw1 = mm * w1;
    f_steady = f_prev + mw1 * w1;
    for (int i = 0; i < R; ++i) {
      const S tw1 = phi[i] * w1 + (i + 1 < R ? wv[i + 1] : S(0.0));
      k[i] = (kbar[i] + tw1 * mw1) / f_steady;
    }
    close_loop();
    phase = Phase::kSteady;
  }

  void close_loop() {
    for (int i = 0; i < R; ++i) closed[i] = phi[i] - k[i];
  }

  // After the Riccati steps, instead of the Chandrasekhar steps: the
  // augmented form (arma_initial_state.hpp) from step `next`, with the gain
  // K = T R of a known state; p keeps P_next, from which the state's
  // remaining uncertainty is taken at the end.
  void start_augmented() {
    for (int i = 0; i < R; ++i) {
      k[i] = phi[i] + (i + 1 < R ? sel[i + 1] : S(0.0));
      hv[i] = uy[i] = u1[i] = 0;
    }
    hv[0] = 1.0;
    close_loop();
    augmented = true;
    augmented_from = next;
    phase = Phase::kAugmented;
  }

  // One step of the augmented form at t == next (the vector kernels run
  // the same arithmetic): u += h v, the steady step with F = 1, h <- h C.
  void augmented_step(std::span<const double> y, double shift, bool ones) {
    const S vy = (y[next] - shift) - ay[0], v1 = 1.0 - a1[0];
    for (int j = 0; j < R; ++j) {
      uy[j] += hv[j] * vy;
      if (ones) u1[j] += hv[j] * v1;
    }
    steady_step(y, shift, ones, nullptr);
    // (h C)_0 = sum of h_i C_i0, the newest h_0 last (the shortest chain
    // from step to step); (h C)_j = h_{j-1}.
    S h0 = hv[R - 1] * closed[R - 1];
    for (int i = R - 2; i >= 0; --i) h0 = h0 + hv[i] * closed[i];
    for (int j = R - 1; j > 0; --j) hv[j] = hv[j - 1];
    hv[0] = h0;
    if (next == y.size()) phase = Phase::kDone;
  }

  // One steady step at t == next.
  void steady_step(std::span<const double> y, double shift, bool ones, double* raw) {
    const std::size_t t = next;
    const double yt = y[t] - shift;
    const S vy = yt - ay[0];
    syy += vy * vy;
    if (raw) raw[t] = value(vy);
    const S a0 = ay[0];
    for (int i = 0; i + 1 < R; ++i) ay[i] = (ay[i + 1] + k[i] * yt) + closed[i] * a0;
    ay[R - 1] = k[R - 1] * yt + closed[R - 1] * a0;
    if (ones) {
      const S v1 = 1.0 - a1[0];
      sy1 += vy * v1;
      s11 += v1 * v1;
      const S b0 = a1[0];
      for (int i = 0; i + 1 < R; ++i) a1[i] = (a1[i + 1] + k[i]) + closed[i] * b0;
      a1[R - 1] = k[R - 1] + closed[R - 1] * b0;
    }
    next = t + 1;
  }

  void step(std::span<const double> y, double shift, bool ones, double* raw, double* fvals) {
    if (phase == Phase::kChandrasekhar) {
      chandrasekhar(y, shift, ones, raw, fvals);
    } else if (phase == Phase::kSteady) {
      steady_step(y, shift, ones, raw);
    }
  }

  // The sums; `steady_from` is where the steady state began (n: never).
  SumsOf<S> finish(std::size_t n, std::size_t steady_from, double* fvals) {
    using std::log;
    logf.flush();
    sums.logf = logf.sum;
    if (steady_from < n) {
      const S f = f_steady;
      sums.logf += static_cast<double>(n - steady_from) * log(f);
      if (fvals) std::fill(fvals + steady_from, fvals + n, value(f));
      const S inv_f = 1.0 / f;
      sums.syy += syy * inv_f;
      sums.sy1 += sy1 * inv_f;
      sums.s11 += s11 * inv_f;
    }
    return sums;
  }
};

}  // namespace model_identifier::arma_filter::detail
