#include "kalibr_yaml.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "noise_units.hpp"

namespace allan {
namespace {

// Always with a decimal point and a signed exponent: YAML 1.1 readers
// (PyYAML, which Kalibr uses) read "1e-05" as a string, "1.000000e-05" as a float.
std::string yaml_float(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.6e", v);
  return text;
}

KalibrAxisValue axis_value(const StreamResult& r, NoiseTerm term, double to_si) {
  const FittedTerm& f = r.fit.term(term);
  KalibrAxisValue a;
  a.label = r.label;
  if (f.resolved) {
    a.value = f.value * to_si;
    a.std_error = f.std_error * to_si;
  } else {
    a.value = f.upper_bound * to_si;
    a.upper_bound = true;
  }
  return a;
}

double largest(const std::vector<KalibrAxisValue>& axes, const char* what) {
  double v = 0.0;
  for (const auto& a : axes) {
    if (!std::isfinite(a.value)) {
      throw std::invalid_argument("channel '" + a.label + "': its " + what +
                                  " is neither resolved by the fit nor bounded by the curve's "
                                  "confidence intervals; no Kalibr value can be given");
    }
    v = std::max(v, a.value);
  }
  return v;
}

// A plain scalar when it is one (Kalibr's own files write /imu0 unquoted),
// else single-quoted with quotes doubled.
std::string yaml_string(const std::string& text) {
  const bool plain = !text.empty() &&
                     (text[0] == '/' || std::isalpha(static_cast<unsigned char>(text[0]))) &&
                     text.find_first_not_of(
                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                         "0123456789_/.-") == std::string::npos;
  if (plain) return text;
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

void describe_axes(std::string& out, const char* what, const KalibrSensor& s, const char* n_unit,
                   const char* k_unit) {
  out += "# " + std::string(what) + " axes (N: white noise density, K: random walk):\n";
  for (std::size_t i = 0; i < s.noise_density.size(); ++i) {
    const auto& n = s.noise_density[i];
    const auto& k = s.random_walk[i];
    char line[400];
    auto how = [](const KalibrAxisValue& a) {
      char t[64];
      if (a.upper_bound) return std::string("upper bound, not resolved by the fit");
      std::snprintf(t, sizeof t, "+- %.2e, fit", a.std_error);
      return std::string(t);
    };
    std::snprintf(line, sizeof line, "#   %s: N = %.6e %s (%s); K = %.6e %s (%s)\n",
                  n.label.c_str(), n.value, n_unit, how(n).c_str(), k.value, k_unit,
                  how(k).c_str());
    out += line;
  }
}

}  // namespace

KalibrModel kalibr_model(const std::vector<StreamResult>& results, double g,
                         const KalibrOptions& options) {
  if (!(options.inflation > 0.0 && std::isfinite(options.inflation))) {
    throw std::invalid_argument("Kalibr inflation factor must be positive and finite");
  }
  KalibrModel model;
  std::string units_seen;
  for (const auto& r : results) {
    const RateUnit unit = parse_rate_unit(r.unit, g);
    KalibrSensor* sensor = unit.quantity == Quantity::kAcceleration  ? &model.accelerometer
                           : unit.quantity == Quantity::kAngularRate ? &model.gyroscope
                                                                     : nullptr;
    if (sensor == nullptr) {
      units_seen += (units_seen.empty() ? "'" : ", '") + r.unit + "'";
      continue;
    }
    sensor->noise_density.push_back(axis_value(r, NoiseTerm::kWhite, unit.to_si));
    sensor->random_walk.push_back(axis_value(r, NoiseTerm::kRateRandomWalk, unit.to_si));
    if (model.update_rate_hz == 0.0) {
      model.update_rate_hz = r.curve.sample_rate_hz;
    } else if (model.update_rate_hz != r.curve.sample_rate_hz) {
      model.mixed_rates = true;
      model.update_rate_hz = std::max(model.update_rate_hz, r.curve.sample_rate_hz);
    }
  }
  if (model.accelerometer.noise_density.empty() && model.gyroscope.noise_density.empty()) {
    throw std::invalid_argument(
        "a Kalibr file needs channels in an acceleration unit (m/s^2, g, mg, ug) or an "
        "angular-rate unit (rad/s, deg/s, deg/h); the channels have " +
        (units_seen.empty() ? std::string("no unit") : "units " + units_seen) +
        " (set channel_units)");
  }
  for (KalibrSensor* s : {&model.accelerometer, &model.gyroscope}) {
    s->noise_density_value = largest(s->noise_density, "white noise") * options.inflation;
    s->random_walk_value = largest(s->random_walk, "rate random walk") * options.inflation;
  }
  return model;
}

std::string kalibr_yaml(const KalibrModel& model, const KalibrOptions& options) {
  std::string out =
      "# IMU noise model for Kalibr (imu.yaml), written by driftflow's allan_sink.\n"
      "# Continuous-time values in SI units, from the IEEE Std 952/1293 model\n"
      "#   AVAR(tau) = 3 Q^2/tau^2 + N^2/tau + (2 ln2/pi) B^2 + K^2 tau/3 + R^2 tau^2/2\n"
      "# fitted to each channel's overlapping Allan variance (weighted least squares over the\n"
      "# whole curve; see the noise_fit block of the JSON beside this file):\n"
      "#   *_noise_density = N (white noise, the -1/2 slope)\n"
      "#   *_random_walk   = K (rate random walk, the +1/2 slope)\n"
      "# One value per sensor: the largest over its axes. A term the fit did not resolve on\n"
      "# an axis enters as its upper bound (the largest value the curve's confidence\n"
      "# intervals allow), which errs on the safe side.\n";
  char line[200];
  std::snprintf(line, sizeof line,
                "# Inflation factor: %g (multiplies all four values; 1 = as fitted).\n",
                options.inflation);
  out += line;
  if (model.mixed_rates) {
    out += "# The channels have different sample rates; update_rate is the highest.\n";
  }
  const bool have_accel = !model.accelerometer.noise_density.empty();
  const bool have_gyro = !model.gyroscope.noise_density.empty();
  if (have_accel)
    describe_axes(out, "Accelerometer", model.accelerometer, "m/s^2/sqrt(Hz)", "m/s^3/sqrt(Hz)");
  if (have_gyro)
    describe_axes(out, "Gyroscope", model.gyroscope, "rad/s/sqrt(Hz)", "rad/s^2/sqrt(Hz)");
  if (!have_accel)
    out += "# No channel in an acceleration unit: accelerometer_* are not written.\n";
  if (!have_gyro) out += "# No channel in an angular-rate unit: gyroscope_* are not written.\n";
  out += "\nrostopic: " + yaml_string(options.rostopic) +
         "  # set to the topic your IMU publishes on\n";
  out += "update_rate: " + yaml_float(model.update_rate_hz) + "  # Hz\n";
  if (have_accel) {
    out += "accelerometer_noise_density: " + yaml_float(model.accelerometer.noise_density_value) +
           "  # m/s^2/sqrt(Hz)\n";
    out += "accelerometer_random_walk: " + yaml_float(model.accelerometer.random_walk_value) +
           "  # m/s^3/sqrt(Hz)\n";
  }
  if (have_gyro) {
    out += "gyroscope_noise_density: " + yaml_float(model.gyroscope.noise_density_value) +
           "  # rad/s/sqrt(Hz)\n";
    out += "gyroscope_random_walk: " + yaml_float(model.gyroscope.random_walk_value) +
           "  # rad/s^2/sqrt(Hz)\n";
  }
  return out;
}

}  // namespace allan
