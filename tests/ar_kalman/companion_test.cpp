// p = 2 and p = 3 companion-form filters against a direct dense-matrix Kalman
// filter in numpy and scipy.linalg.solve_discrete_are
// (tests/fixtures/ar_kalman/make_reference.py -> companion_reference.txt).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "kalman_filter.hpp"

namespace {

using namespace ar_kalman;

struct Case {
  std::string name;
  std::size_t p = 0, n = 0;
  double q = 0, r = 0;
  std::map<std::string, std::vector<double>> rows;
};

std::vector<Case> load() {
  const std::string path =
      std::string(DRIFTFLOW_FIXTURE_DIR) + "/ar_kalman/companion_reference.txt";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "missing fixture " << path;
  std::vector<Case> cases;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "case") {
      cases.emplace_back();
      words >> cases.back().name >> cases.back().p >> cases.back().q >> cases.back().r >>
          cases.back().n;
      continue;
    }
    double v;
    while (words >> v) cases.back().rows[key].push_back(v);
  }
  return cases;
}

TEST(Companion, MatchesDirectMatrixFilterAndScipyDare) {
  const auto cases = load();
  ASSERT_EQ(cases.size(), 2u);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const ArModel m{c.rows.at("phi"), c.q, c.r};
    ASSERT_EQ(m.phi.size(), c.p);
    const auto& z = c.rows.at("z");
    ASSERT_EQ(z.size(), c.n);

    auto adaptive = make_filter(m, {});
    std::vector<double> out(c.n), innov(c.n);
    adaptive->run(z, out, innov, c.n, 1, 0);
    for (std::size_t k = 0; k < c.n; ++k) {
      EXPECT_NEAR(out[k], c.rows.at("adaptive_out")[k], 1e-12) << k;
      EXPECT_NEAR(innov[k], c.rows.at("innovation")[k], 1e-12) << k;
    }

    FilterOptions o;
    o.gain = Gain::kSteady;
    auto steady = make_filter(m, o);
    const auto gain = steady->gain();
    for (std::size_t i = 0; i < c.p; ++i) EXPECT_NEAR(gain[i], c.rows.at("steady_gain")[i], 1e-12);
    EXPECT_NEAR(steady->prior_variance(), c.rows.at("steady_prior00")[0], 1e-12);
    steady->run(z, out, {}, c.n, 1, 0);
    for (std::size_t k = 0; k < c.n; ++k) EXPECT_NEAR(out[k], c.rows.at("steady_out")[k], 1e-12);
  }
}

// The steady gain depends on q / r only, and the prior variance scales with
// q and r (the DARE is homogeneous), so scipy's solution holds at any scale
// of the variances: at 1e-200 or 1e200 the products of the recursion would
// underflow or overflow unless it is solved at the variances' own scale.
// AR(1), the closed form, too.
TEST(Companion, SteadyGainIsScipysAtAnyScaleOfTheVariances) {
  for (const Case& c : load()) {
    for (const double scale : {1e-200, 1e-160, 1e160, 1e200}) {
      SCOPED_TRACE(c.name + ", variances times " + std::to_string(std::log10(scale)));
      FilterOptions o;
      o.gain = Gain::kSteady;
      const auto steady = make_filter({c.rows.at("phi"), c.q * scale, c.r * scale}, o);
      const auto gain = steady->gain();
      for (std::size_t i = 0; i < c.p; ++i)
        EXPECT_NEAR(gain[i], c.rows.at("steady_gain")[i], 1e-12);
      EXPECT_NEAR(steady->prior_variance() / scale, c.rows.at("steady_prior00")[0], 1e-12);
    }
  }
  const double a = 0.9, q = 0.01, r = 0.1;
  const double b = r * (1 - a * a) - q;
  const double prior = (-b + std::sqrt(b * b + 4 * q * r)) / 2;
  for (const double scale : {1e-200, 1e200}) {
    FilterOptions o;
    o.gain = Gain::kSteady;
    const auto steady = make_filter({{a}, q * scale, r * scale}, o);
    EXPECT_NEAR(steady->gain()[0], prior / (prior + r), 1e-14);
    EXPECT_NEAR(steady->prior_variance() / scale, prior, 1e-14);
  }
}

TEST(Companion, HigherOrderUsesTheBoundedDynamicPathAndAgreesWithOrderThree) {
  // An AR(5) whose last two coefficients are 0 is the AR(3): same outputs.
  const ArModel m3{{0.5, 0.2, -0.3}, 0.1, 0.05};
  const ArModel m5{{0.5, 0.2, -0.3, 0.0, 0.0}, 0.1, 0.05};
  std::vector<double> z(200);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = std::sin(0.3 * i) + 0.1 * std::cos(1.7 * i);
  for (Gain g : {Gain::kAdaptive, Gain::kSteady}) {
    FilterOptions o;
    o.gain = g;
    std::vector<double> a(z.size()), b(z.size());
    make_filter(m3, o)->run(z, a, {}, z.size(), 1, 0);
    make_filter(m5, o)->run(z, b, {}, z.size(), 1, 0);
    for (std::size_t k = 0; k < z.size(); ++k) EXPECT_NEAR(a[k], b[k], 1e-11) << k;
  }
}

}  // namespace
