#include "white_state_filter.hpp"

#include <stdexcept>

namespace ar_kalman {
namespace {

class WhiteStateFilter final : public KalmanFilter {
 public:
  WhiteStateFilter(const ArModel& model, const FilterOptions& options)
      : model_(model), inner_(make_filter(as_ar1(model), options)) {}

  void run(std::span<const double> z, std::span<double> out, std::span<double> innovation,
           std::size_t n, std::size_t stride, std::size_t offset) override {
    inner_->run(z, out, innovation, n, stride, offset);
  }
  void set_model(const ArModel& model) override {
    inner_->set_model(as_ar1(model));
    model_ = model;
  }
  const ArModel& model() const override { return model_; }
  std::vector<double> gain() const override { return inner_->gain(); }
  double prior_variance() const override { return inner_->prior_variance(); }
  double state() const override { return inner_->state(); }
  FilterSnapshot snapshot() const override { return inner_->snapshot(); }
  void restore(const FilterSnapshot& snapshot) override { inner_->restore(snapshot); }

 private:
  static ArModel as_ar1(const ArModel& model) {
    if (!model.phi.empty()) {
      throw std::invalid_argument("white-state filter: the model has AR coefficients");
    }
    return {{0.0}, model.q, model.r};
  }

  ArModel model_;
  std::unique_ptr<KalmanFilter> inner_;
};

}  // namespace

std::unique_ptr<KalmanFilter> make_white_state_filter(const ArModel& model,
                                                      const FilterOptions& options) {
  return std::make_unique<WhiteStateFilter>(model, options);
}

}  // namespace ar_kalman
