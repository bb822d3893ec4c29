#pragma once
// The exact likelihood of an ARMA model from a step t0 on as the
// conditional one plus the integral over the state's remaining
// uncertainty (internal to arma_filter.cpp).
//
// The Kalman filter's steps up to t0 leave the state alpha_t0 ~ N(a, P)
// with P = V + R R', V = T W T' for the filtered covariance W of
// alpha_{t0-1}. Given alpha_{t0-1}, the innovations from t0 on are those of
// the fixed recursion a_{t+1} = C a_t + K y_t, v_t = y_t - a_{t,0}, with
// K = T R and C = T - K Z (first column -(theta_1, ..., theta_{r-1}, 0),
// ones on the superdiagonal): the innovations filter at its steady gain,
// F = 1. From a they are v = e - H T delta, delta ~ N(0, W), the rows
// h_t = Z C^(t - t0) of H. Integrating delta out (de Jong 1991), with
// S = H'H and u = H'e:
//   sum log F = log det(I + S V),
//   sum v^2/F = e'e - u' V (I + S V)^-1 u,
// and the same for the cross and ones sums of the GLS mean. A step costs
// about one and a half steady steps; the Kalman filter's gain would
// converge at the rate of the MA roots, which near the unit circle
// outlasts the record, in Chandrasekhar steps three to four times as
// costly: the filters choose this form there (arma_filter.cpp). Started
// after the Riccati steps, not from P_0, so that the level of a series far
// from zero and an ill-conditioned P_0 (AR roots near the unit circle)
// are already absorbed: V is small and the sums above do not cancel.
#include <cstddef>

namespace model_identifier::arma_filter::detail {

struct InitialStateTerms {
  double logdet = 0;               // log det(I + S V)
  double yy = 0, y1 = 0, o11 = 0;  // u_y' V (I + S V)^-1 u_y, u_y' .. u_1, u_1' .. u_1
};

// closed: C's first column; v: V; uy, u1: the sums u of the series and
// of the series of ones (u1 used when `ones`); m: the number of steps the
// sums ran over. logdet is NaN where the terms are not to be trusted: V
// not a covariance, h grown far beyond 1 (kMostGrowth), I + L' S L not
// positive definite. Of fixed size
// R, so that the few small products cost little beside the record's steps.
template <int R>
InitialStateTerms initial_state_terms(const double (&closed)[R], const double (&v)[R][R],
                                      const double (&uy)[R], const double (&u1)[R], std::size_t m,
                                      bool ones);

}  // namespace model_identifier::arma_filter::detail
