#include "noise_units.hpp"

#include <driftflow/units.hpp>
#include <numbers>

namespace allan {
namespace {

constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;
constexpr double kSecondsPerHour = 3600.0;
constexpr double kSqrtSecondsPerHour = 60.0;

}  // namespace

RateUnit parse_rate_unit(const std::string& unit, double g) {
  // The framework's table, so that what validation accepts and what is
  // reported agree; `g` is the sink's gravity for g, mg and ug.
  const driftflow::UnitInfo info = driftflow::parse_unit(unit, g);
  RateUnit r;
  r.text = unit;
  if (info.unit_class == driftflow::UnitClass::kAcceleration) {
    r.quantity = Quantity::kAcceleration;
  } else if (info.unit_class == driftflow::UnitClass::kAngularRate) {
    r.quantity = Quantity::kAngularRate;
  } else {
    return r;
  }
  r.to_si = info.to_si();
  return r;
}

const char* quantity_name(Quantity quantity) {
  switch (quantity) {
    case Quantity::kAcceleration:
      return "acceleration";
    case Quantity::kAngularRate:
      return "angular rate";
    case Quantity::kUnknown:
      break;
  }
  return "unknown";
}

std::string term_name(NoiseTerm term, Quantity quantity) {
  switch (term) {
    case NoiseTerm::kQuantization:
      return "quantization noise";
    case NoiseTerm::kWhite:
      if (quantity == Quantity::kAcceleration) return "velocity random walk";
      if (quantity == Quantity::kAngularRate) return "angle random walk";
      return "white noise";
    case NoiseTerm::kBiasInstability:
      return "bias instability";
    case NoiseTerm::kRateRandomWalk:
      return quantity == Quantity::kAcceleration ? "acceleration random walk" : "rate random walk";
    case NoiseTerm::kRateRamp:
      return quantity == Quantity::kAcceleration ? "acceleration ramp" : "rate ramp";
  }
  return "?";
}

std::string stream_term_unit(NoiseTerm term, const std::string& unit) {
  static constexpr const char* kSuffixes[] = {"*s", "/sqrt(Hz)", "", "*sqrt(Hz)", "/s"};
  const char* suffix = kSuffixes[static_cast<std::size_t>(term)];
  if (unit.empty()) return term == NoiseTerm::kBiasInstability ? "1" : std::string("1") + suffix;
  return unit + suffix;
}

std::vector<Expressed> express(NoiseTerm term, const RateUnit& unit, double value, double g) {
  if (unit.quantity == Quantity::kUnknown) return {{value, stream_term_unit(term, unit.text)}};
  const double si = value * unit.to_si;
  if (unit.quantity == Quantity::kAcceleration) {
    const double to_ug = 1e6 / g;
    switch (term) {
      case NoiseTerm::kQuantization:
        return {{si, "m/s"}};
      case NoiseTerm::kWhite:
        return {{si, "m/s^2/sqrt(Hz)"},
                {si * kSqrtSecondsPerHour, "m/s/sqrt(h)"},
                {si * to_ug, "ug/sqrt(Hz)"}};
      case NoiseTerm::kBiasInstability:
        return {{si, "m/s^2"}, {si * 1e3 / g, "mg"}, {si * to_ug, "ug"}};
      case NoiseTerm::kRateRandomWalk:
        // m/s^3/sqrt(Hz) = m s^-2.5; m/s/h^(3/2) multiplies by 3600^1.5.
        return {{si, "m/s^3/sqrt(Hz)"},
                {si * kSecondsPerHour * kSqrtSecondsPerHour, "m/s/h^(3/2)"},
                {si * to_ug, "ug/sqrt(s)"}};
      case NoiseTerm::kRateRamp:
        return {{si, "m/s^3"}, {si * kSecondsPerHour * kSecondsPerHour, "m/s/h^2"}};
    }
  }
  const double deg = si * kDegreesPerRadian;
  switch (term) {
    case NoiseTerm::kQuantization:
      return {{si, "rad"}, {deg, "deg"}};
    case NoiseTerm::kWhite:
      return {{si, "rad/s/sqrt(Hz)"},
              {deg * kSqrtSecondsPerHour, "deg/sqrt(h)"},
              {deg, "deg/s/sqrt(Hz)"}};
    case NoiseTerm::kBiasInstability:
      return {{si, "rad/s"}, {deg * kSecondsPerHour, "deg/h"}, {deg, "deg/s"}};
    case NoiseTerm::kRateRandomWalk:
      return {{si, "rad/s^2/sqrt(Hz)"},
              {deg * kSecondsPerHour * kSqrtSecondsPerHour, "deg/h/sqrt(h)"}};
    case NoiseTerm::kRateRamp:
      return {{si, "rad/s^2"}, {deg * kSecondsPerHour * kSecondsPerHour, "deg/h^2"}};
  }
  return {};
}

}  // namespace allan
