#pragma once
// The ARMA Kalman filter of arma_filter.hpp run on dual numbers: the sums
// and, beside each, its derivatives with respect to up to kTangents
// parameters on which the AR and MA coefficients depend, in one pass.
// The same phases as the plain filter's Kalman steps, exact throughout: the
// Riccati steps from the stationary P_0 (whose derivatives solve the
// differentiated Lyapunov equation), the Chandrasekhar steps, and the
// steady state once the gain has converged, where the derivatives of F and
// K are those at the switch and only the state's are carried on. Where the
// gain would not converge within the record the plain filter integrates
// the state out instead (arma_initial_state.hpp) and this one runs the
// Chandrasekhar steps on: the same likelihood, its value equal to the
// plain one's to rounding there, not to the bit. Internal to
// ArmaLikelihood::profile_gradient.
//
// Its cost: on 12,000 samples one pass for ARMA(2,2) takes 1.0 ms, 30 plain
// passes (0.032 ms); the 2k probes of a central-difference gradient, filtered
// together four to a vector, cost far less. A search on exact gradients
// took 6.3 s for the uncentered static record's identification against
// 1.1 s, so the searches keep central differences and the exact gradient
// gives each fit's convergence verdict.
#include <span>

#include "arma_filter.hpp"
#include "dual.hpp"

namespace model_identifier::arma_filter {

struct TangentSystem {
  int r = 1;
  Dual phi[kMaxState];  // transition's first column, as System::phi
  Dual sel[kMaxState];  // selection vector, as System::sel
  double noise = 0;     // measurement noise relative to sigma^2 (a constant)
};

// The sums of the filter of `s` on y - shift (and on a series of ones
// when `ones`), with their derivatives.
SumsOf<Dual> run_tangent_filter(const TangentSystem& s, std::span<const double> y, double shift,
                                bool ones);

}  // namespace model_identifier::arma_filter
