#pragma once
// Kalman filter for the AR(p) drift model in companion form:
//
//   state  s_k = [x_k, x_{k-1}, ..., x_{k-p+1}]',  s_k = Phi s_{k-1} + G w_k
//   Phi = [phi_1 ... phi_p; I_{p-1} 0],  G = e_1,  Q = q e_1 e_1'
//   z_k = H s_k + v_k,  H = e_1'
//
//   predict  s- = Phi s
//            P- = Phi P Phi' + Q      covariance "textbook" (default)
//            P- = P + Q               covariance "paper": the study's equation, kept
//                                     for reproduction (it omits Phi, i.e. phi^2 for p=1)
//   update   e = z - s-(0)            innovation
//            S = P-(0,0) + r,  K = P- e_1 / S
//            s = s- + K e,  P = P- - K S K'
//   output   s(0), the filtered x_k
//
// Gain "adaptive" runs the whole recursion; "steady" uses the constant gain
// of the stationary prior covariance (the DARE solution, see riccati.hpp),
// the cheapest form for an embedded target: 2p multiply-adds per sample.
//
// p = 1, 2, 3 use fixed-size Eigen matrices; larger p (up to kMaxOrder) use
// Eigen matrices with a fixed maximum size, which live inline too: nothing is
// allocated per sample in any case.
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "ar_model.hpp"

namespace ar_kalman {

enum class Covariance { kTextbook, kPaper };
enum class Gain { kAdaptive, kSteady };

inline constexpr std::size_t kMaxOrder = 16;

struct FilterOptions {
  Covariance covariance = Covariance::kTextbook;
  Gain gain = Gain::kAdaptive;
  // Initial state covariance P_0 = p0 * I; < 0 means the stationary state
  // covariance of the model (q times the Toeplitz matrix of g(0..p-1)),
  // or 1e6 * max(q, r) * I when the model is not stationary.
  double p0 = -1.0;
};

// What run() carries from one sample to the next beyond the model and the
// options, for checkpoints (docs/checkpoint.md): the state estimate, the
// covariances and the gain, exactly.
struct FilterSnapshot {
  std::vector<double> x;        // state estimate s, p values
  std::vector<double> p;        // posterior covariance P, p x p, column-major
  std::vector<double> p_prior;  // the last prior covariance P- (prior_variance())
  std::vector<double> k;        // gain K (steady: the constant one)
  double steady_prior = 0.0;    // steady gain: P-(0,0) of the DARE solution
  bool converged = false;       // adaptive AR(1): P reached its fixed point
};

class KalmanFilter {
 public:
  virtual ~KalmanFilter() = default;
  // Filters z[offset + i*stride], i < n, into out (same layout); writes the
  // innovations likewise when `innovation` is not empty.
  virtual void run(std::span<const double> z, std::span<double> out, std::span<double> innovation,
                   std::size_t n, std::size_t stride, std::size_t offset) = 0;
  // Replaces the model by one of the same order (else std::invalid_argument:
  // make a new filter); keeps the state estimate and P, recomputes the
  // steady gain.
  virtual void set_model(const ArModel& model) = 0;
  virtual const ArModel& model() const = 0;
  // Current gain K (steady: the constant one) and prior variance P-(0,0).
  virtual std::vector<double> gain() const = 0;
  virtual double prior_variance() const = 0;
  virtual double state() const = 0;

  virtual FilterSnapshot snapshot() const = 0;
  // Into a filter make_filter() made with the same model and options: it
  // then filters the rest of the input bit for bit as the one the snapshot
  // was taken from. Throws std::invalid_argument for another order.
  virtual void restore(const FilterSnapshot& snapshot) = 0;
};

// p = 0 (phi empty) is the white state of white_state_filter.hpp: the
// constant gain q / (q + r). Throws std::invalid_argument when p > kMaxOrder,
// q < 0, r < 0, q + r == 0, or the steady gain does not converge.
std::unique_ptr<KalmanFilter> make_filter(const ArModel& model, const FilterOptions& options);

}  // namespace ar_kalman
