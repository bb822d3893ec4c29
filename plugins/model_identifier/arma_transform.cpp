#include "arma_transform.hpp"

#include <cmath>
#include <stdexcept>

namespace model_identifier {

void constrain_stationary(std::span<const double> unconstrained, std::span<double> out) {
  const int n = static_cast<int>(unconstrained.size());
  if (n > kMaxTransformOrder) throw std::invalid_argument("constrain_stationary: order > 8");
  double y[kMaxTransformOrder][kMaxTransformOrder] = {};
  for (int k = 0; k < n; ++k) {
    const double r = unconstrained[k] / std::sqrt(1.0 + unconstrained[k] * unconstrained[k]);
    for (int i = 0; i < k; ++i) y[k][i] = y[k - 1][i] + r * y[k - 1][k - i - 1];
    y[k][k] = r;
  }
  for (int i = 0; i < n; ++i) out[i] = -y[n - 1][i];
}

void constrain_stationary_jacobian(std::span<const double> unconstrained, std::span<double> out,
                                   std::span<double> jacobian) {
  const int n = static_cast<int>(unconstrained.size());
  if (n > kMaxTransformOrder) throw std::invalid_argument("constrain_stationary: order > 8");
  // constrain_stationary's recursion, y[k][i] = y[k-1][i] + r_k y[k-1][k-i-1],
  // differentiated: dy[k][i][j] = d y[k][i] / d u_j.
  constexpr int kMax = kMaxTransformOrder;
  double y[kMax][kMax] = {}, dy[kMax][kMax][kMax] = {};
  for (int k = 0; k < n; ++k) {
    const double u = unconstrained[k];
    const double s = 1.0 + u * u;
    const double r = u / std::sqrt(s);
    const double dr = 1.0 / (s * std::sqrt(s));  // d r / d u = (1 + u^2)^(-3/2)
    for (int i = 0; i < k; ++i) {
      y[k][i] = y[k - 1][i] + r * y[k - 1][k - i - 1];
      for (int j = 0; j < k; ++j) dy[k][i][j] = dy[k - 1][i][j] + r * dy[k - 1][k - i - 1][j];
      dy[k][i][k] = dr * y[k - 1][k - i - 1];
    }
    y[k][k] = r;
    dy[k][k][k] = dr;
  }
  for (int i = 0; i < n; ++i) {
    out[i] = -y[n - 1][i];
    for (int j = 0; j < n; ++j) jacobian[i * n + j] = -dy[n - 1][i][j];
  }
}

bool unconstrain_stationary(std::span<const double> constrained, std::span<double> out) {
  const int n = static_cast<int>(constrained.size());
  if (n > kMaxTransformOrder) throw std::invalid_argument("unconstrain_stationary: order > 8");
  if (n == 0) return true;
  double y[kMaxTransformOrder][kMaxTransformOrder] = {};
  for (int i = 0; i < n; ++i) y[n - 1][i] = -constrained[i];
  for (int k = n - 1; k > 0; --k) {
    const double d = 1.0 - y[k][k] * y[k][k];
    if (!(d > 0)) return false;
    for (int i = 0; i < k; ++i) y[k - 1][i] = (y[k][i] - y[k][k] * y[k][k - i - 1]) / d;
  }
  for (int k = 0; k < n; ++k) {
    const double r = y[k][k];
    if (!(std::abs(r) < 1.0)) return false;
    out[k] = r / std::sqrt(1.0 - r * r);
  }
  return true;
}

bool is_stationary(std::span<const double> coefficients) {
  // Step-down (reverse Levinson): stationary iff every partial
  // autocorrelation has |r| < 1.
  const int n = static_cast<int>(coefficients.size());
  if (n > kMaxTransformOrder) throw std::invalid_argument("is_stationary: order > 8");
  double scratch[kMaxTransformOrder];
  return unconstrain_stationary(coefficients, std::span<double>(scratch, n));
}

}  // namespace model_identifier
