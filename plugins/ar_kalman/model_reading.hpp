#pragma once
// How ar_kalman reads a model sent on its `model` port. model_identifier can
// send any ARMA(p, q) it fitted; the filter's state space is AR(p) plus
// white measurement noise, so:
//
//   - ARMA(0, 0), white noise: AR(0), a white state (white_state_filter.hpp);
//   - ARMA(p, 0): AR(p), as sent;
//   - ARMA(p, q), q > 0: the AR part phi_1..phi_p is filtered, the MA terms
//     are not part of the state space and are left out, with a note. When
//     the model carries q and r (model_identifier's AR(1) + noise reading of
//     ARMA(1,1)), that MA(1) term is exactly the measurement noise r, and the
//     note says so.
//
// Plain fields, so the core does not depend on the wire format.
#include <string>
#include <vector>

namespace ar_kalman {

struct SentModel {
  std::vector<double> ar;             // phi_1 .. phi_p, may be empty
  std::vector<double> ma;             // theta_1 .. theta_q, may be empty
  double innovation_variance = 0.0;   // sigma^2 of the ARMA innovations; <= 0: not sent
  double process_variance = 0.0;      // q; <= 0: not sent
  double measurement_variance = 0.0;  // r; <= 0: not sent
  // The AR part of the AR(p) + noise model q and r were fitted with (exact
  // likelihood); empty when not sent. Filtered with instead of `ar`.
  std::vector<double> state_ar;
};

struct ModelReading {
  std::vector<double> phi;  // the AR part to filter with (empty: AR(0))
  double q = -1.0;          // < 0: not given by the model
  double r = -1.0;          // < 0: not given by the model
  std::string form;         // "AR(0), white state", "AR(2)", "ARMA(1,1): AR part" ...
  std::string note;         // what was left out and why; empty when nothing
};

// Throws std::invalid_argument for non-finite coefficients or variances.
ModelReading read_sent_model(const SentModel& sent);

}  // namespace ar_kalman
