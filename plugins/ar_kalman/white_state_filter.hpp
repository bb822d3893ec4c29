#pragma once
// The Kalman filter of an AR(0) model, a white state:
//
//   x_k = w_k,  w ~ N(0, q);   z_k = x_k + v_k,  v ~ N(0, r)
//
// Nothing carries over from one sample to the next: the prediction is
// x- = 0 with P- = q (textbook covariance), so the optimal filter is the
// constant gain x_k = K z_k, K = q / (q + r), from the first sample on, and
// z itself when r = 0. With the study's "paper" covariance (P- = P + Q) the
// gain is not constant: it follows that recursion, as for p >= 1.
//
// It is the p = 1 filter with phi = 0 (the same code, the same numbers),
// reporting the model it was given (phi empty).
#include <memory>

#include "kalman_filter.hpp"

namespace ar_kalman {

// model.phi must be empty; q, r as for make_filter.
std::unique_ptr<KalmanFilter> make_white_state_filter(const ArModel& model,
                                                      const FilterOptions& options);

}  // namespace ar_kalman
