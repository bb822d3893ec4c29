#include "adf.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace model_identifier {
namespace {

int trend_terms(AdfRegression regression) {
  switch (regression) {
    case AdfRegression::kNone:
      return 0;
    case AdfRegression::kConstant:
      return 1;
    case AdfRegression::kConstantTrend:
      return 2;
  }
  return 0;
}

// Design of adfuller for `lag` lagged differences, as statsmodels builds it:
// row i explains dx[lag + i] (dx[j] = x[j+1] - x[j]) by the deterministic
// terms (1, i + 1), the level x[lag + i] and dx[lag + i - 1 .. i]. `rows` lets
// the lag search use the sample of the largest lag (the last `rows` rows).
// Column order: deterministic terms, lagged differences 1..lag, level last
// (so the level's t-value is read from the last diagonal of R).
void build_design(std::span<const double> x, AdfRegression regression, int lag, int rows,
                  Eigen::MatrixXd& design, Eigen::VectorXd& y) {
  const int n = static_cast<int>(x.size());
  const int ntrend = trend_terms(regression);
  const int first = n - 1 - rows;  // index in dx of the first explained difference
  design.resize(rows, ntrend + lag + 1);
  y.resize(rows);
  for (int i = 0; i < rows; ++i) {
    const int t = first + i;  // explains dx[t] = x[t+1] - x[t]
    int c = 0;
    if (ntrend >= 1) design(i, c++) = 1.0;
    if (ntrend >= 2) design(i, c++) = static_cast<double>(i + 1);
    for (int j = 1; j <= lag; ++j) design(i, c++) = x[t - j + 1] - x[t - j];
    design(i, c) = x[t];
    y[i] = x[t + 1] - x[t];
  }
}

struct Nested {
  Eigen::VectorXd qty;           // Q' y (all rows)
  Eigen::VectorXd diag;          // diagonal of R
  Eigen::VectorXd column_norms;  // of the design's columns
};

// One Householder QR of the design gives every leading-column sub-regression:
// ssr(k) = sum_{j>=k} (Q'y)_j^2 (no cancellation), and the last coefficient of the k-column
// fit has t = (Q'y)_{k-1} sign(R_kk) / s.
Nested nested_qr(const Eigen::MatrixXd& design, const Eigen::VectorXd& y) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(design);
  Nested out;
  out.qty = y;
  out.qty.applyOnTheLeft(qr.householderQ().adjoint());  // no n x n Q is formed
  out.diag = qr.matrixQR().diagonal();
  out.column_norms = design.colwise().norm().transpose();
  return out;
}

double ssr_of(const Nested& nested, int k) {
  return nested.qty.tail(nested.qty.size() - k).squaredNorm();
}

// |R_jj| is what column j has outside the span of the columns before it;
// against that column's own norm, not R's largest diagonal, so that the
// test does not depend on the series' scale (the constant and trend
// columns do not scale with it: against R's largest diagonal a record in
// units of 1e-12 or 1e12 was called rank deficient).
void require_full_rank(const Nested& nested, const char* what) {
  for (Eigen::Index j = 0; j < nested.diag.size(); ++j) {
    if (!(std::abs(nested.diag[j]) > 1e-12 * nested.column_norms[j])) {
      throw std::invalid_argument(std::string("adf_test: ") + what +
                                  " regression is rank deficient (constant or degenerate series)");
    }
  }
}

}  // namespace

AdfResult adf_test(std::span<const double> x, const AdfOptions& options) {
  const int n = static_cast<int>(x.size());
  const int ntrend = trend_terms(options.regression);
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(x[i])) {
      throw std::invalid_argument("adf_test: sample " + std::to_string(i) + " is not finite");
    }
  }
  int maxlag = options.maxlag;
  if (maxlag < 0) {
    maxlag = static_cast<int>(std::ceil(12.0 * std::pow(n / 100.0, 0.25)));
    maxlag = std::min(n / 2 - ntrend - 1, maxlag);
    if (maxlag < 0) {
      throw std::invalid_argument("adf_test: " + std::to_string(n) +
                                  " samples are too few for the '" +
                                  std::string(to_string(options.regression)) + "' regression");
    }
  } else if (maxlag > n / 2 - ntrend - 1) {
    throw std::invalid_argument(
        "adf_test: maxlag " + std::to_string(maxlag) +
        " must be at most n/2 - 1 - ntrend = " + std::to_string(n / 2 - ntrend - 1));
  }
  double lo = x.empty() ? 0 : x[0], hi = lo;
  for (double v : x) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(hi > lo)) throw std::invalid_argument("adf_test: the series is constant");

  AdfResult result;
  result.regression = options.regression;
  result.maxlag = maxlag;
  Eigen::MatrixXd design;
  Eigen::VectorXd y;
  int usedlag = maxlag;
  if (options.autolag != AdfAutolag::kNone) {
    // Lag search on the common sample of the largest lag, as statsmodels.
    const int rows = n - 1 - maxlag;
    build_design(x, options.regression, maxlag, rows, design, y);
    // Our column order is (trend, lags 1..maxlag, level); statsmodels'
    // candidate k uses (trend, level, lags 1..k). Reorder so that the
    // candidates are leading-column prefixes: trend, level, lags.
    Eigen::MatrixXd ordered(design.rows(), design.cols());
    ordered.leftCols(ntrend) = design.leftCols(ntrend);
    ordered.col(ntrend) = design.col(design.cols() - 1);
    ordered.rightCols(maxlag) = design.middleCols(ntrend, maxlag);
    const Nested nested = nested_qr(ordered, y);
    require_full_rank(nested, "lag-search");
    const double m = rows;
    const double log_2pi = std::log(2.0 * std::numbers::pi);
    double best_ic = 0;
    int best_lag = -1;
    if (options.autolag == AdfAutolag::kTStat) {
      constexpr double kStop = 1.6448536269514722;  // norm.ppf(0.95), as statsmodels
      for (int lag = maxlag; lag >= 0; --lag) {
        const int k = ntrend + 1 + lag;
        const double s = std::sqrt(ssr_of(nested, k) / (m - k));
        best_ic = std::abs(nested.qty[k - 1] / s);
        best_lag = lag;
        if (best_ic >= kStop) break;
      }
    } else {
      const bool bic = options.autolag == AdfAutolag::kBic;
      for (int lag = 0; lag <= maxlag; ++lag) {
        const int k = ntrend + 1 + lag;
        const double llf = -m / 2.0 * (log_2pi + std::log(ssr_of(nested, k) / m) + 1.0);
        const double ic = -2.0 * llf + (bic ? std::log(m) : 2.0) * k;
        // statsmodels takes min over (ic, lag) tuples: ties go to the smaller lag.
        if (best_lag < 0 || ic < best_ic) best_ic = ic, best_lag = lag;
      }
    }
    usedlag = best_lag;
    result.icbest = best_ic;
  }
  const int rows = n - 1 - usedlag;
  build_design(x, options.regression, usedlag, rows, design, y);
  const Nested final_fit = nested_qr(design, y);
  require_full_rank(final_fit, "final");
  const int k = static_cast<int>(design.cols());
  const double s = std::sqrt(ssr_of(final_fit, k) / (rows - k));
  const double diag = final_fit.diag[k - 1];
  result.statistic = final_fit.qty[k - 1] * (diag < 0 ? -1.0 : 1.0) / s;
  result.usedlag = usedlag;
  result.nobs = rows;
  result.pvalue = mackinnon_pvalue(result.statistic, options.regression);
  result.critical = mackinnon_critical_values(options.regression, rows);
  return result;
}

}  // namespace model_identifier
