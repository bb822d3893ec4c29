#include "model_reading.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ar_kalman {
namespace {

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void require_finite(const std::vector<double>& v, const char* what) {
  for (double x : v) {
    if (!std::isfinite(x)) {
      throw std::invalid_argument(std::string("the model's ") + what +
                                  " coefficients contain a non-finite value");
    }
  }
}

}  // namespace

ModelReading read_sent_model(const SentModel& sent) {
  require_finite(sent.ar, "AR");
  require_finite(sent.ma, "MA");
  for (double v : {sent.innovation_variance, sent.process_variance, sent.measurement_variance}) {
    if (!std::isfinite(v)) throw std::invalid_argument("the model has a non-finite variance");
  }
  require_finite(sent.state_ar, "state AR");
  ModelReading m;
  m.phi = sent.ar;
  if (sent.process_variance > 0.0) m.q = sent.process_variance;
  if (sent.measurement_variance > 0.0) m.r = sent.measurement_variance;
  if (!sent.state_ar.empty() && m.q > 0.0 && m.r > 0.0) {
    // q and r belong to this AR(p): the state model fitted with them.
    m.phi = sent.state_ar;
    m.form = "AR(" + std::to_string(sent.state_ar.size()) + ") + measurement noise";
    if (!sent.ma.empty() || sent.state_ar != sent.ar) {
      m.note = "filtering with the AR(" + std::to_string(sent.state_ar.size()) +
               ") + measurement-noise model fitted by exact likelihood, not the AR part of the "
               "ARMA(" +
               std::to_string(sent.ar.size()) + "," + std::to_string(sent.ma.size()) + ") model";
    }
    return m;
  }
  const std::string p = std::to_string(sent.ar.size());
  if (sent.ma.empty()) {
    m.form = sent.ar.empty() ? "AR(0), white state" : "AR(" + p + ")";
    return m;
  }
  std::string theta;
  for (double t : sent.ma) theta += (theta.empty() ? "" : ", ") + fmt(t);
  const std::string arma = "ARMA(" + p + "," + std::to_string(sent.ma.size()) + ")";
  m.form = arma + ": AR part" + (sent.ar.empty() ? " AR(0), white state" : " AR(" + p + ")");
  m.note = arma + " model: the MA terms theta = [" + theta +
           "] are not part of the AR(p) + measurement-noise state space; filtering with the AR "
           "part only";
  if (sent.ar.size() == 1 && sent.ma.size() == 1 && m.q > 0.0 && m.r > 0.0) {
    m.note +=
        " (the model's q and r are its AR(1) + white-noise reading, in which the MA(1) "
        "term is the measurement noise r: nothing is lost)";
  }
  return m;
}

}  // namespace ar_kalman
