#include "riccati.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ar_kalman {

namespace {

// The DARE is homogeneous: P(c q, c r) = c P(q, r). Solved at the scale of
// max(q, r) rounded to a power of two, so that the products q r and P P'
// neither underflow (variances below ~1e-154 gave K = 0) nor overflow
// (above ~1e154: NaN), and so that at every other scale each operation
// gives the same bits as unscaled (a power of two scales exactly).
int scale_exponent(double q, double r) { return std::ilogb(std::max(q, r)); }

}  // namespace

double scalar_dare(double a, double q, double r) {
  if (!(q >= 0.0) || !(r >= 0.0) || !(q + r > 0.0)) {
    throw std::invalid_argument("scalar_dare: need q >= 0, r >= 0, q + r > 0");
  }
  const int e = scale_exponent(q, r);
  q = std::ldexp(q, -e);
  r = std::ldexp(r, -e);
  const double b = r * (1.0 - a * a) - q;
  // Written to avoid cancellation when b > 0: P = 2 q r / (b + sqrt(b^2 + 4 q r)).
  const double root = std::sqrt(b * b + 4.0 * q * r);
  return std::ldexp(b > 0.0 ? 2.0 * q * r / (b + root) : (root - b) / 2.0, e);
}

Eigen::MatrixXd iterate_dare(const Eigen::MatrixXd& a, double q, double r,
                             const Eigen::MatrixXd& p0, int max_iterations) {
  const double q_given = q, r_given = r;
  const int e = q + r > 0.0 ? scale_exponent(q, r) : 0;
  q = std::ldexp(q, -e);
  r = std::ldexp(r, -e);
  Eigen::MatrixXd p = p0.unaryExpr([e](double v) { return std::ldexp(v, -e); });
  Eigen::MatrixXd next(p.rows(), p.cols());
  for (int it = 0; it < max_iterations; ++it) {
    const double s = p(0, 0) + r;
    // Posterior: P - P e1 e1' P / s, then predict.
    const Eigen::MatrixXd post = p - p.col(0) * p.row(0) / s;
    next = a * post * a.transpose();
    next(0, 0) += q;
    next = 0.5 * (next + next.transpose());
    const double change = (next - p).cwiseAbs().maxCoeff();
    p.swap(next);
    if (change <= 1e-14 * p.cwiseAbs().maxCoeff())
      return p.unaryExpr([e](double v) { return std::ldexp(v, e); });
  }
  throw std::runtime_error(
      "steady-state Riccati recursion did not converge in " + std::to_string(max_iterations) +
      " iterations (q = " + std::to_string(q_given) + ", r = " + std::to_string(r_given) + ")");
}

}  // namespace ar_kalman
