#include "arma_initial_state.hpp"

#include <Eigen/Dense>
#include <bit>
#include <cmath>
#include <limits>

namespace model_identifier::arma_filter::detail {

namespace {

template <int R>
using Square = Eigen::Matrix<double, R, R>;
template <int R>
using Column = Eigen::Matrix<double, R, 1>;

// S = sum of (C^t)' e_1 e_1' C^t over t < n, by doubling on the bits of
// n: S_2c = S_c + (C^c)' S_c C^c, S_c+1 = S_c + (row 0 of C^c)' (row 0 of
// C^c). Three or four products of R x R matrices per bit of n, the same whatever the
// MA roots (near the unit circle the terms do not decay).
template <int R>
Square<R> sum_of_h_squares(const Square<R>& c, std::size_t n) {
  Square<R> s = Square<R>::Zero(), power = Square<R>::Identity();
  for (int bit = std::bit_width(n) - 1; bit >= 0; --bit) {
    s += power.transpose() * s * power;
    power = power * power;
    if ((n >> bit) & 1) {
      s += power.row(0).transpose() * power.row(0);
      power = power * c;
    }
  }
  return s;
}

// The largest mean square of h_t,0 accepted.
constexpr double kMostGrowth = 1e4;

}  // namespace

template <int R>
InitialStateTerms initial_state_terms(const double (&closed)[R], const double (&v)[R][R],
                                      const double (&uy)[R], const double (&u1)[R], std::size_t m,
                                      bool ones) {
  Square<R> c = Square<R>::Zero(), p = Square<R>::Zero();
  for (int i = 0; i < R; ++i) {
    c(i, 0) = closed[i];
    if (i + 1 < R) c(i, i + 1) = 1.0;
    for (int j = 0; j < R; ++j) p(i, j) = v[i][j];
  }
  const Square<R> s = sum_of_h_squares<R>(c, m);
  InitialStateTerms out;
  // sum h_t,0^2 is about m where a single MA root nears the unit circle;
  // far more, and h grew with t (roots repeated near the circle, h ~ t^k):
  // then S, u and V's products span more digits than a double holds.
  if (!(s(0, 0) <= kMostGrowth * static_cast<double>(m))) {
    out.logdet = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  // V = L L' (pivoted LDL', rounding below zero in D clipped): then
  // det(I + S V) = det(I + L' S L) and u' V (I + S V)^-1 u =
  // (L' u)' (I + L' S L)^-1 (L' u), with I + L' S L symmetric and its
  // eigenvalues at least 1, so that its Cholesky factor exists and
  // log det >= 0.
  const Eigen::LDLT<Square<R>> ldlt(p);
  const double d_max = ldlt.vectorD().maxCoeff();
  if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() < -1e-12 * d_max) {
    out.logdet = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  Square<R> l = ldlt.matrixL();
  const Column<R> d = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt();
  l = ldlt.transpositionsP().transpose() * (l * d.asDiagonal());
  const Eigen::LLT<Square<R>> llt(Square<R>::Identity() + l.transpose() * s * l);
  if (llt.info() != Eigen::Success) {
    out.logdet = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  Column<R> by, b1;
  for (int i = 0; i < R; ++i) by[i] = uy[i], b1[i] = ones ? u1[i] : 0.0;
  const Square<R> factor = llt.matrixL();
  out.logdet = 2.0 * factor.diagonal().array().log().sum();
  const Column<R> wy = llt.matrixL().solve(l.transpose() * by);
  out.yy = wy.squaredNorm();
  if (ones) {
    const Column<R> w1 = llt.matrixL().solve(l.transpose() * b1);
    out.y1 = wy.dot(w1);
    out.o11 = w1.squaredNorm();
  }
  return out;
}

#define DRIFTFLOW_INITIAL_STATE_TERMS(R)                                                       \
  template InitialStateTerms initial_state_terms<R>(const double(&)[R], const double(&)[R][R], \
                                                    const double(&)[R], const double(&)[R],    \
                                                    std::size_t, bool);
DRIFTFLOW_INITIAL_STATE_TERMS(1)
DRIFTFLOW_INITIAL_STATE_TERMS(2)
DRIFTFLOW_INITIAL_STATE_TERMS(3)
DRIFTFLOW_INITIAL_STATE_TERMS(4)
DRIFTFLOW_INITIAL_STATE_TERMS(5)
DRIFTFLOW_INITIAL_STATE_TERMS(6)
DRIFTFLOW_INITIAL_STATE_TERMS(7)
DRIFTFLOW_INITIAL_STATE_TERMS(8)
DRIFTFLOW_INITIAL_STATE_TERMS(9)

}  // namespace model_identifier::arma_filter::detail
