#include "listen_address.hpp"

#include <gtest/gtest.h>

#include "http_server.hpp"

namespace {

TEST(ListenAddress, ReadsTheForms) {
  auto a = monitor::parse_listen_address("9000");
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, 9000);
  a = monitor::parse_listen_address("0.0.0.0:0");
  EXPECT_EQ(a.host, "0.0.0.0");
  EXPECT_EQ(a.port, 0);
  a = monitor::parse_listen_address("[::1]:8088");
  EXPECT_EQ(a.host, "::1");
  a = monitor::parse_listen_address("localhost:1");
  EXPECT_EQ(a.host, "localhost");
}

TEST(ListenAddress, RefusesWhatIsNotAnAddress) {
  for (const char* bad : {"", ":80", "host:80", "1.2.3.4:", "1.2.3.4:65536", "1.2.3.4:8x", "::1:80",
                          "[::1]80", "[::1"}) {
    EXPECT_THROW(monitor::parse_listen_address(bad), std::invalid_argument) << bad;
  }
}

TEST(ListenAddress, LoopbackIsOnlyThisHost) {
  EXPECT_TRUE(monitor::is_loopback("127.0.0.1"));
  EXPECT_TRUE(monitor::is_loopback("127.3.0.1"));
  EXPECT_TRUE(monitor::is_loopback("::1"));
  EXPECT_TRUE(monitor::is_loopback("localhost"));
  EXPECT_FALSE(monitor::is_loopback("0.0.0.0"));
  EXPECT_FALSE(monitor::is_loopback("::"));
  EXPECT_FALSE(monitor::is_loopback("192.168.1.5"));
}

TEST(ListenAddress, TokensAreLongAndDiffer) {
  const std::string a = monitor::random_token(), b = monitor::random_token();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_NE(a, b);
}

TEST(RequestTarget, QueryValueIsDecoded) {
  EXPECT_EQ(monitor::query_value("/ws?token=ab%2Fc&x=1", "token"), "ab/c");
  EXPECT_EQ(monitor::query_value("/ws?x=1&token=t", "token"), "t");
  EXPECT_EQ(monitor::query_value("/ws?tokens=t", "token"), "");
  EXPECT_EQ(monitor::query_value("/ws", "token"), "");
  EXPECT_EQ(monitor::query_value("/ws?token", "token"), "");
  EXPECT_EQ(monitor::query_value("/?token=%zz", "token"), "%zz");
  EXPECT_EQ(monitor::target_path("/snapshot.json?token=1"), "/snapshot.json");
}

}  // namespace
