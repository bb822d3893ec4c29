#pragma once
// A forward-mode dual number: a value and its derivatives with respect to
// up to kTangents parameters, carried through every operation by the
// chain rule. The Kalman filter run on these (arma_tangent_filter.hpp)
// gives the likelihood's exact gradient in one pass over the record,
// instead of the 2k passes of central differences. Every operation
// computes the value exactly as the same operation on doubles would, so
// the value of a dual computation is the plain computation's to the bit.
#include <array>
#include <cmath>

namespace model_identifier {

// The parameters of the ARMA candidates an identification fits by default
// (p, q <= 3): AR plus MA coefficients.
constexpr int kTangents = 6;

struct Dual {
  double v = 0;
  std::array<double, kTangents> d{};

  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: a constant, every derivative zero

  Dual& operator+=(const Dual& b) {
    v += b.v;
    for (int i = 0; i < kTangents; ++i) d[i] += b.d[i];
    return *this;
  }
  Dual& operator-=(const Dual& b) {
    v -= b.v;
    for (int i = 0; i < kTangents; ++i) d[i] -= b.d[i];
    return *this;
  }
  Dual& operator*=(const Dual& b) { return *this = *this * b; }

  friend Dual operator-(const Dual& a) {
    Dual out;
    out.v = -a.v;
    for (int i = 0; i < kTangents; ++i) out.d[i] = -a.d[i];
    return out;
  }
  friend Dual operator+(Dual a, const Dual& b) { return a += b; }
  friend Dual operator-(Dual a, const Dual& b) { return a -= b; }
  friend Dual operator*(const Dual& a, const Dual& b) {
    Dual out;
    out.v = a.v * b.v;
    for (int i = 0; i < kTangents; ++i) out.d[i] = a.d[i] * b.v + a.v * b.d[i];
    return out;
  }
  friend Dual operator/(const Dual& a, const Dual& b) {
    Dual out;
    out.v = a.v / b.v;
    // (a' b - a b') / b^2 = (a' - (a / b) b') / b
    for (int i = 0; i < kTangents; ++i) out.d[i] = (a.d[i] - out.v * b.d[i]) / b.v;
    return out;
  }
  friend Dual log(const Dual& a) {
    Dual out;
    out.v = std::log(a.v);
    for (int i = 0; i < kTangents; ++i) out.d[i] = a.d[i] / a.v;
    return out;
  }
  friend Dual sqrt(const Dual& a) {
    Dual out;
    out.v = std::sqrt(a.v);
    for (int i = 0; i < kTangents; ++i) out.d[i] = a.d[i] / (2.0 * out.v);
    return out;
  }
};

inline double value(double x) { return x; }
inline double value(const Dual& x) { return x.v; }

}  // namespace model_identifier
