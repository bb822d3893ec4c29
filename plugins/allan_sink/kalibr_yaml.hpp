#pragma once
// Kalibr's IMU noise file (imu.yaml, as kalibr_calibrate_imu_camera reads
// it) from the fitted noise terms: one white-noise density and one random
// walk per sensor, continuous-time, in SI units.
#include <string>
#include <vector>

#include "allan_report.hpp"

namespace allan {

struct KalibrOptions {
  // Multiplies all four noise values; users commonly inflate the Allan
  // figures (unmodelled vibration, temperature) before handing them to an
  // estimator. 1 writes the values as fitted.
  double inflation = 1.0;
  std::string rostopic = "/imu0";
};

// The value one axis contributes: the fitted term where the fit resolved it,
// else its upper bound (an axis whose curve does not show the term still
// bounds it; Kalibr needs a number, and a bound errs on the safe side).
struct KalibrAxisValue {
  std::string label;
  double value = 0.0;  // SI
  double std_error = 0.0;
  bool upper_bound = false;
};

struct KalibrSensor {
  std::vector<KalibrAxisValue> noise_density;  // N per axis
  std::vector<KalibrAxisValue> random_walk;    // K per axis
  double noise_density_value = 0.0;            // largest over the axes, times inflation
  double random_walk_value = 0.0;
};

struct KalibrModel {
  KalibrSensor accelerometer;  // channels in an acceleration unit
  KalibrSensor gyroscope;      // channels in an angular-rate unit
  double update_rate_hz = 0.0;
  bool mixed_rates = false;  // the channels did not all share one sample rate
};

// Throws std::invalid_argument when no channel is an acceleration or an
// angular rate (naming the units it saw) or the inflation is not positive.
KalibrModel kalibr_model(const std::vector<StreamResult>& results, double g,
                         const KalibrOptions& options);

// The file's text: comments saying how each value was obtained, then
// rostopic, update_rate and the four noise values (a sensor with no channel
// is left out, and a comment says so).
std::string kalibr_yaml(const KalibrModel& model, const KalibrOptions& options);

}  // namespace allan
