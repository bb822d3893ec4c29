#pragma once
// Units of the noise terms. A stream's unit says what it measures (an
// acceleration or an angular rate) and its factor to SI (m/s^2, rad/s); each
// term then has its SI unit and the units datasheets and estimators quote:
// m/s/sqrt(h) for a velocity random walk, deg/sqrt(h) for an angle random
// walk, deg/h for a gyroscope's bias instability, and so on.
#include <string>
#include <vector>

#include "noise_fit.hpp"

namespace allan {

enum class Quantity { kAcceleration, kAngularRate, kUnknown };

struct RateUnit {
  Quantity quantity = Quantity::kUnknown;
  double to_si = 1.0;  // value in the stream's unit * to_si = value in m/s^2 or rad/s
  std::string text;    // as the stream gave it
};

// m/s^2 (and spellings: m/s2, m s^-2, m/s**2, m/s²), g (the given standard
// gravity), mg, ug (µg); rad/s, mrad/s, deg/s (°/s, dps), deg/h (°/h).
// Anything else is kUnknown with factor 1: its terms are given in the
// stream's own unit only.
RateUnit parse_rate_unit(const std::string& unit, double g);

// "acceleration", "angular rate" or "unknown".
const char* quantity_name(Quantity quantity);

// What each term is called for this quantity: for the white term, "velocity
// random walk" of an accelerometer and "angle random walk" of a gyroscope.
std::string term_name(NoiseTerm term, Quantity quantity);

struct Expressed {
  double value = 0.0;
  std::string unit;
};

// The unit of a term in the stream's own unit U: U*s, U/sqrt(Hz), U,
// U*sqrt(Hz), U/s (just the suffix when the stream has no unit).
std::string stream_term_unit(NoiseTerm term, const std::string& unit);

// A term's value, given in the stream's unit (stream_term_unit), in its SI
// unit first and then the conventional ones; for an unknown unit only as given.
std::vector<Expressed> express(NoiseTerm term, const RateUnit& unit, double value, double g);

}  // namespace allan
