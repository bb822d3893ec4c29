#include "kalman_filter.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "riccati.hpp"
#include "white_state_filter.hpp"

namespace ar_kalman {
namespace {

// N: compile-time order (or Eigen::Dynamic), MaxN: its bound for inline storage.
template <int N, int MaxN>
class Filter final : public KalmanFilter {
  using Mat = Eigen::Matrix<double, N, N, 0, MaxN, MaxN>;
  using Vec = Eigen::Matrix<double, N, 1, 0, MaxN, 1>;

 public:
  Filter(const ArModel& model, const FilterOptions& options) : options_(options) {
    const Eigen::Index p = static_cast<Eigen::Index>(model.phi.size());
    x_ = Vec::Zero(p);
    x_prior_ = Vec::Zero(p);
    k_ = Vec::Zero(p);
    install(model, /*reset_covariance=*/true);
  }

  void run(std::span<const double> z, std::span<double> out, std::span<double> innovation,
           std::size_t n, std::size_t stride, std::size_t offset) override {
    if (n == 0) return;
    const std::size_t last = offset + (n - 1) * stride;
    if (last >= z.size() || last >= out.size() ||
        (!innovation.empty() && last >= innovation.size())) {
      throw std::invalid_argument("KalmanFilter::run: spans shorter than n samples");
    }
    const bool steady = options_.gain == Gain::kSteady;
    if constexpr (N == 1) {
      if (steady || converged_) {
        run_scalar_steady(z, out, innovation, n, stride, offset);
        return;
      }
    }
    const bool paper = options_.covariance == Covariance::kPaper;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t at = offset + i * stride;
      x_prior_.noalias() = phi_ * x_;
      const double e = z[at] - x_prior_(0);
      if (!steady) {
        const double p_before = p_(0, 0);
        if (paper) {
          p_prior_ = p_;
        } else {
          tmp_.noalias() = phi_ * p_;
          p_prior_.noalias() = tmp_ * phi_.transpose();
        }
        p_prior_(0, 0) += model_.q;
        const double s = p_prior_(0, 0) + model_.r;
        k_ = p_prior_.col(0) / s;
        // P = P- - K S K' = P- - K P-(0,:), kept exactly symmetric.
        p_.noalias() = p_prior_ - s * (k_ * k_.transpose());
        if constexpr (N == 1) {
          // The covariance recursion does not depend on the data: once P
          // maps to itself exactly, every later gain is this one, and the
          // rest is the steady filter (same gain, the recursion of
          // run_scalar_steady: results equal to within rounding, 1e-15).
          if (p_(0, 0) == p_before) {
            converged_ = true;
            x_.noalias() = x_prior_ + k_ * e;
            out[at] = x_(0);
            if (!innovation.empty()) innovation[at] = e;
            if (i + 1 < n) run_scalar_steady(z, out, innovation, n - i - 1, stride, at + stride);
            return;
          }
        }
      }
      x_.noalias() = x_prior_ + k_ * e;
      out[at] = x_(0);
      if (!innovation.empty()) innovation[at] = e;
    }
  }

  void set_model(const ArModel& model) override {
    // The state and matrices have the order's size (fixed for p <= 3): a
    // model of another order needs a new filter (make_filter).
    if (model.phi.size() != model_.phi.size()) {
      throw std::invalid_argument("KalmanFilter::set_model: order " +
                                  std::to_string(model.phi.size()) + " instead of " +
                                  std::to_string(model_.phi.size()) + "; make a new filter");
    }
    install(model, /*reset_covariance=*/false);
  }

  const ArModel& model() const override { return model_; }
  std::vector<double> gain() const override { return {k_.data(), k_.data() + k_.size()}; }
  double prior_variance() const override {
    return options_.gain == Gain::kSteady ? steady_prior_ : p_prior_(0, 0);
  }
  double state() const override { return x_(0); }

  // x_prior_ and tmp_ are scratch that run() writes before it reads them;
  // phi_ follows from the model.
  FilterSnapshot snapshot() const override {
    FilterSnapshot s;
    s.x.assign(x_.data(), x_.data() + x_.size());
    s.p.assign(p_.data(), p_.data() + p_.size());
    s.p_prior.assign(p_prior_.data(), p_prior_.data() + p_prior_.size());
    s.k.assign(k_.data(), k_.data() + k_.size());
    s.steady_prior = steady_prior_;
    s.converged = converged_;
    return s;
  }

  void restore(const FilterSnapshot& s) override {
    const std::size_t p = static_cast<std::size_t>(x_.size());
    if (s.x.size() != p || s.k.size() != p || s.p.size() != p * p || s.p_prior.size() != p * p) {
      throw std::invalid_argument("KalmanFilter::restore: a snapshot of " +
                                  std::to_string(s.x.size()) + " states for order " +
                                  std::to_string(p));
    }
    std::copy(s.x.begin(), s.x.end(), x_.data());
    std::copy(s.p.begin(), s.p.end(), p_.data());
    std::copy(s.p_prior.begin(), s.p_prior.end(), p_prior_.data());
    std::copy(s.k.begin(), s.k.end(), k_.data());
    steady_prior_ = s.steady_prior;
    converged_ = s.converged;
  }

 private:
  void install(const ArModel& model, bool reset_covariance) {
    const Eigen::Index p = static_cast<Eigen::Index>(model.phi.size());
    model_ = model;
    converged_ = false;
    phi_ = Mat::Zero(p, p);
    for (Eigen::Index j = 0; j < p; ++j) phi_(0, j) = model.phi[static_cast<std::size_t>(j)];
    for (Eigen::Index i = 1; i < p; ++i) phi_(i, i - 1) = 1.0;
    if (reset_covariance || options_.gain == Gain::kSteady) {
      p_ = initial_covariance(model, p);
      p_prior_ = p_;
      tmp_ = p_;
    }
    if (options_.gain == Gain::kSteady) {
      const Eigen::MatrixXd a = options_.covariance == Covariance::kPaper
                                    ? Eigen::MatrixXd::Identity(p, p)
                                    : Eigen::MatrixXd(phi_);
      Eigen::MatrixXd prior;
      if (p == 1) {
        prior = Eigen::MatrixXd::Constant(1, 1, scalar_dare(a(0, 0), model.q, model.r));
      } else {
        prior = iterate_dare(a, model.q, model.r, Eigen::MatrixXd(p_));
      }
      steady_prior_ = prior(0, 0);
      k_ = Vec(prior.col(0) / (prior(0, 0) + model.r));
    }
  }

  Mat initial_covariance(const ArModel& model, Eigen::Index p) const {
    Mat p0 = Mat::Identity(p, p);
    if (options_.p0 >= 0.0) return p0 * options_.p0;
    if (is_stationary(model.phi)) {
      const auto g = unit_ar_autocovariance(model.phi, static_cast<std::size_t>(p));
      for (Eigen::Index i = 0; i < p; ++i) {
        for (Eigen::Index j = 0; j < p; ++j) {
          p0(i, j) = model.q * g[static_cast<std::size_t>(std::abs(i - j))];
        }
      }
      if (model.q > 0.0) return p0;
    }
    return p0 * (1e6 * std::max(model.q, model.r));
  }

  // AR(1) with a constant gain K: x_k = phi x_{k-1} + K (z_k - phi x_{k-1})
  // = a x_{k-1} + K z_k with a = (1 - K) phi. Eight samples at a time,
  //   x_{k+j} = a^(j+1) x_{k-1} + c_j,  c_j = a c_{j-1} + K z_{k+j},
  // so the chain that carries the state from one block to the next is one
  // multiply-add per eight samples; the c_j do not depend on the state and
  // overlap with it. Same numbers as the one-step form within rounding.
  void run_scalar_steady(std::span<const double> z, std::span<double> out,
                         std::span<double> innovation, std::size_t n, std::size_t stride,
                         std::size_t offset) {
    constexpr std::size_t kBlock = 8;
    const double phi = phi_(0, 0);
    const double k = k_(0);
    const double a = (1.0 - k) * phi;
    double power[kBlock];  // a^1 .. a^8
    power[0] = a;
#pragma GCC unroll 8
    for (std::size_t j = 1; j < kBlock; ++j) power[j] = power[j - 1] * a;
    double x = x_(0);
    const double* zp = z.data() + offset;
    double* op = out.data() + offset;
    std::size_t i = 0;
    if (innovation.empty() && stride == 1) {
      // One channel, the common case: the products K z and the outputs
      // a^(j+1) x + c_j are independent across j and vectorize.
      for (; i + kBlock <= n; i += kBlock) {
        double c[kBlock];
        // Unrolled whole, so c and the powers stay in registers.
#pragma GCC unroll 8
        for (std::size_t j = 0; j < kBlock; ++j) c[j] = k * zp[i + j];
#pragma GCC unroll 8
        for (std::size_t j = 1; j < kBlock; ++j) c[j] += a * c[j - 1];
#pragma GCC unroll 8
        for (std::size_t j = 0; j < kBlock; ++j) op[i + j] = power[j] * x + c[j];
        // The same expression as the last output: the state never waits
        // for a store to be read back.
        x = power[kBlock - 1] * x + c[kBlock - 1];
      }
    } else if (innovation.empty()) {
      for (; i + kBlock <= n; i += kBlock) {
        double c[kBlock];
        c[0] = k * zp[i * stride];
#pragma GCC unroll 8
        for (std::size_t j = 1; j < kBlock; ++j) c[j] = a * c[j - 1] + k * zp[(i + j) * stride];
#pragma GCC unroll 8
        for (std::size_t j = 0; j + 1 < kBlock; ++j) op[(i + j) * stride] = power[j] * x + c[j];
        x = power[kBlock - 1] * x + c[kBlock - 1];
        op[(i + kBlock - 1) * stride] = x;
      }
    }
    double* ep = innovation.empty() ? nullptr : innovation.data() + offset;
    for (; i < n; ++i) {
      const double zi = zp[i * stride];
      if (ep != nullptr) ep[i * stride] = zi - phi * x;
      x = a * x + k * zi;
      op[i * stride] = x;
    }
    x_(0) = x;
  }

  bool converged_ = false;
  FilterOptions options_;
  ArModel model_;
  Mat phi_, p_, p_prior_, tmp_;
  Vec x_, x_prior_, k_;
  double steady_prior_ = 0.0;
};

void check(const ArModel& m) {
  if (m.phi.size() > kMaxOrder) {
    throw std::invalid_argument("AR order p = " + std::to_string(m.phi.size()) +
                                " not supported (0.." + std::to_string(kMaxOrder) + ")");
  }
  for (double v : m.phi) {
    if (!std::isfinite(v)) throw std::invalid_argument("phi contains a non-finite value");
  }
  if (!(m.q >= 0.0) || !std::isfinite(m.q)) {
    throw std::invalid_argument("q must be finite and >= 0, got " + std::to_string(m.q));
  }
  if (!(m.r >= 0.0) || !std::isfinite(m.r)) {
    throw std::invalid_argument("r must be finite and >= 0, got " + std::to_string(m.r));
  }
  if (!(m.q + m.r > 0.0)) throw std::invalid_argument("q and r are both 0");
}

}  // namespace

std::unique_ptr<KalmanFilter> make_filter(const ArModel& model, const FilterOptions& options) {
  check(model);
  switch (model.phi.size()) {
    case 0:
      return make_white_state_filter(model, options);
    case 1:
      return std::make_unique<Filter<1, 1>>(model, options);
    case 2:
      return std::make_unique<Filter<2, 2>>(model, options);
    case 3:
      return std::make_unique<Filter<3, 3>>(model, options);
    default:
      return std::make_unique<Filter<Eigen::Dynamic, static_cast<int>(kMaxOrder)>>(model, options);
  }
}

}  // namespace ar_kalman
