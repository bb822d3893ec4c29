// Every model model_identifier can send is read into something the filter
// runs: ARMA(0,0) as AR(0), ARMA(p,0) as sent, MA terms left out with a note.
#include "model_reading.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "kalman_filter.hpp"

namespace {

using namespace ar_kalman;

TEST(ModelReading, WhiteNoiseIsAnAr0Model) {
  SentModel s;
  s.innovation_variance = 0.01;
  const ModelReading m = read_sent_model(s);
  EXPECT_TRUE(m.phi.empty());
  EXPECT_EQ(m.form, "AR(0), white state");
  EXPECT_LT(m.q, 0);  // not sent: the node decides (ar_kalman plugin)
  EXPECT_LT(m.r, 0);
  EXPECT_TRUE(m.note.empty());
  EXPECT_NO_THROW(make_filter({m.phi, s.innovation_variance, 0.0}, {}));
}

TEST(ModelReading, ArModelsAreTakenAsSent) {
  SentModel s;
  s.ar = {0.5, -0.2};
  s.process_variance = 0.3;
  s.measurement_variance = 0.1;
  const ModelReading m = read_sent_model(s);
  EXPECT_EQ(m.phi, s.ar);
  EXPECT_EQ(m.q, 0.3);
  EXPECT_EQ(m.r, 0.1);
  EXPECT_EQ(m.form, "AR(2)");
  EXPECT_TRUE(m.note.empty());
}

TEST(ModelReading, MaTermsAreLeftOutWithANote) {
  SentModel s;
  s.ar = {0.7, 0.1, -0.05};
  s.ma = {0.4, 0.2};
  const ModelReading m = read_sent_model(s);
  EXPECT_EQ(m.phi, s.ar);
  EXPECT_EQ(m.form, "ARMA(3,2): AR part AR(3)");
  EXPECT_NE(m.note.find("theta = [0.4, 0.2]"), std::string::npos) << m.note;
  EXPECT_NE(m.note.find("AR part only"), std::string::npos) << m.note;

  SentModel ma_only;
  ma_only.ma = {0.6};
  const ModelReading w = read_sent_model(ma_only);
  EXPECT_TRUE(w.phi.empty());
  EXPECT_EQ(w.form, "ARMA(0,1): AR part AR(0), white state");
  EXPECT_FALSE(w.note.empty());
}

TEST(ModelReading, Arma11WithItsNoiseSplitLosesNothing) {
  SentModel s;
  s.ar = {0.8};
  s.ma = {-0.3};
  s.process_variance = 0.01;
  s.measurement_variance = 0.02;
  const ModelReading m = read_sent_model(s);
  EXPECT_NE(m.note.find("nothing is lost"), std::string::npos) << m.note;
  s.measurement_variance = 0;  // no valid split sent
  EXPECT_EQ(read_sent_model(s).note.find("nothing is lost"), std::string::npos);
}

TEST(ModelReading, NonFiniteValuesAreRefused) {
  SentModel s;
  s.ar = {std::nan("")};
  EXPECT_THROW(read_sent_model(s), std::invalid_argument);
  s.ar = {0.5};
  s.innovation_variance = INFINITY;
  EXPECT_THROW(read_sent_model(s), std::invalid_argument);
}

TEST(ModelReading, TheStateModelOfTheNoiseSplitIsFilteredWhenItComesWithQAndR) {
  SentModel s;
  s.ar = {0.6, 0.1};  // the ARMA's AR part
  s.ma = {-0.2};
  s.state_ar = {0.75};  // the AR(1) + noise model q and r were fitted with
  s.process_variance = 0.01;
  s.measurement_variance = 0.02;
  ModelReading m = read_sent_model(s);
  EXPECT_EQ(m.phi, std::vector<double>({0.75}));
  EXPECT_EQ(m.form, "AR(1) + measurement noise");
  EXPECT_DOUBLE_EQ(m.q, 0.01);
  EXPECT_DOUBLE_EQ(m.r, 0.02);
  EXPECT_NE(m.note.find("exact likelihood"), std::string::npos) << m.note;
  // Without q and r the state model means nothing: the ARMA's AR part it is.
  s.process_variance = 0;
  m = read_sent_model(s);
  EXPECT_EQ(m.phi, std::vector<double>({0.6, 0.1}));
  s.state_ar = {std::nan("")};
  EXPECT_THROW(read_sent_model(s), std::invalid_argument);
}

}  // namespace
