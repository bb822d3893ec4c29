// Where the Kalman gain would not converge within the record (an MA root
// near the unit circle), the filters integrate the state's remaining
// uncertainty out after their Riccati steps instead of running the
// Chandrasekhar steps to the end (arma_initial_state.hpp). The llf must be
// the exact one (initial_state_reference.json: 40-digit arithmetic, made
// by make_initial_state_reference.py beside it), the profiles must agree
// with the Chandrasekhar steps' where both are accurate (the AVX2 kernels
// against the scalar lanes: batched_likelihood_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "arma_filter.hpp"
#include "arma_likelihood.hpp"
#include "test_support.hpp"

namespace model_identifier {
namespace {

const nlohmann::json& reference() {
  static const nlohmann::json j = driftflow::testing::read_json(
      std::string(DRIFTFLOW_FIXTURE_DIR) + "/model_identifier/initial_state_reference.json");
  return j;
}

class WithoutAugmentedForm {
 public:
  WithoutAugmentedForm() { arma_filter::allow_augmented_form(false); }
  ~WithoutAugmentedForm() { arma_filter::allow_augmented_form(true); }
};

TEST(InitialState, TheLikelihoodIsTheExactOneNearTheUnitCircle) {
  const std::vector<double> y = reference()["series"].get<std::vector<double>>();
  for (const auto& c : reference()["cases"]) {
    const std::vector<double> phi = c["ar"].get<std::vector<double>>();
    const std::vector<double> theta = c["ma"].get<std::vector<double>>();
    const ArmaLikelihood likelihood(y, static_cast<int>(phi.size()), static_cast<int>(theta.size()),
                                    false);
    const double exact = c["llf"].get<double>();
    const double ours = likelihood.loglike(phi, theta, c["mean"], c["sigma2"]);
    const std::string where = c["name"].get<std::string>() + ", mean " + c["mean"].dump();
    // 1e-9 of n, the scale of the llf at the profile (the worst case here:
    // 2.6e-7 with an AR root at 0.9999). With a triple AR root at 0.99 the
    // Riccati steps start from an ill-conditioned P_0: 5.4e-4 off with the
    // mean 0, where the Chandrasekhar steps alone are 2.5e-3 off.
    const bool ill_conditioned = where.find("0.99 x 3") != std::string::npos;
    const double tolerance = (ill_conditioned ? 1e-6 : 1e-9) * static_cast<double>(y.size());
    EXPECT_NEAR(ours, exact, tolerance) << where;
  }
}

// The profiles of both trends at points where the gain does and does not
// converge, against the Chandrasekhar steps run to the end of the record.
TEST(InitialState, ProfilesAgreeWithTheChandrasekharSteps) {
  const std::vector<double> y = reference()["series"].get<std::vector<double>>();
  for (const auto& c : reference()["cases"]) {
    const std::string name = c["name"].get<std::string>();
    if (name.find("0.99 x 3") != std::string::npos) continue;  // the steps drift there
    const std::vector<double> phi = c["ar"].get<std::vector<double>>();
    const std::vector<double> theta = c["ma"].get<std::vector<double>>();
    for (const bool constant : {false, true}) {
      const ArmaLikelihood likelihood(y, static_cast<int>(phi.size()),
                                      static_cast<int>(theta.size()), constant);
      const ArmaLikelihood::Profile augmented = likelihood.profile(phi, theta);
      ArmaLikelihood::Profile steps;
      {
        const WithoutAugmentedForm chandrasekhar;
        steps = likelihood.profile(phi, theta);
      }
      const std::string where = name + (constant ? ", trend c" : ", trend n");
      EXPECT_NEAR(augmented.llf, steps.llf, 1e-9 * std::abs(steps.llf) + 1e-7) << where;
      EXPECT_NEAR(augmented.sigma2, steps.sigma2, 1e-9 * steps.sigma2) << where;
      EXPECT_NEAR(augmented.mean, steps.mean, 1e-9 * (1.0 + std::abs(steps.mean))) << where;
    }
  }
}

// The augmented form runs at the reference points (its sums are not the
// Chandrasekhar steps' to the bit), and where its terms cannot be trusted
// the Chandrasekhar steps run instead (the same bits as without it): an MA
// root of multiplicity three at 0.9995, whose h grows as t^2.
TEST(InitialState, RunsWhereItPaysAndGivesWayWhereItCannotBeTrusted) {
  const std::vector<double> y = reference()["series"].get<std::vector<double>>();
  for (const auto& c : reference()["cases"]) {
    const std::string name = c["name"].get<std::string>();
    if (name.find("0.99 x 3") != std::string::npos || c["mean"].get<double>() != 0.0) continue;
    const std::vector<double> phi = c["ar"].get<std::vector<double>>();
    const std::vector<double> theta = c["ma"].get<std::vector<double>>();
    const ArmaLikelihood likelihood(y, static_cast<int>(phi.size()), static_cast<int>(theta.size()),
                                    true);
    const double augmented = likelihood.profile(phi, theta).llf;
    const WithoutAugmentedForm chandrasekhar;
    EXPECT_NE(augmented, likelihood.profile(phi, theta).llf) << name;
  }
  const double root = 0.9995;
  const std::vector<double> phi{0.5}, theta{-3 * root, 3 * root * root, -root * root * root};
  const ArmaLikelihood likelihood(y, 1, 3, true);
  const ArmaLikelihood::Profile with = likelihood.profile(phi, theta);
  const WithoutAugmentedForm chandrasekhar;
  const ArmaLikelihood::Profile without = likelihood.profile(phi, theta);
  EXPECT_EQ(with.llf, without.llf);
  EXPECT_EQ(with.mean, without.mean);
  EXPECT_TRUE(std::isfinite(with.llf));
}

}  // namespace
}  // namespace model_identifier
