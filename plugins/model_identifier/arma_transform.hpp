#pragma once
// The reparameterization statsmodels' SARIMAX uses by default to keep an
// AR polynomial stationary and an MA polynomial invertible (Jones 1980;
// Monahan 1984): each unconstrained value u_k maps to a partial
// autocorrelation u_k / sqrt(1 + u_k^2) in (-1, 1), and the Durbin-Levinson
// recursion turns those into polynomial coefficients.
#include <span>

namespace model_identifier {

// statsmodels constrain_stationary_univariate: phi with a stationary
// 1 - phi_1 L - ... - phi_p L^p. Works in place on at most 8 values.
void constrain_stationary(std::span<const double> unconstrained, std::span<double> out);

// constrain_stationary and its Jacobian: jacobian[i n + j] =
// d out_i / d unconstrained_j (n = unconstrained.size()); out is
// constrain_stationary's to the bit.
void constrain_stationary_jacobian(std::span<const double> unconstrained, std::span<double> out,
                                   std::span<double> jacobian);

// statsmodels unconstrain_stationary_univariate (the inverse). Returns false
// when `constrained` is not stationary (some partial autocorrelation |r| >= 1).
bool unconstrain_stationary(std::span<const double> constrained, std::span<double> out);

// True when 1 - c_1 z - ... - c_n z^n has all roots outside the unit circle.
bool is_stationary(std::span<const double> coefficients);

constexpr int kMaxTransformOrder = 8;

}  // namespace model_identifier
