#include "listen_address.hpp"

#include <gtest/gtest.h>

#include "http_server.hpp"
#include "request_routing.hpp"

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

monitor::Decision route(std::string_view method, const std::string& target, bool upgrade,
                        const std::string& token) {
  return monitor::route_request(method, target, upgrade, token, {"127.0.0.1:8088", "", true});
}

unsigned status_of(const monitor::Decision& d) {
  return std::holds_alternative<monitor::Refusal>(d) ? std::get<monitor::Refusal>(d).status : 200u;
}

TEST(RequestRouting, EachPathMethodAndTokenCase) {
  using monitor::Route;
  const auto status = status_of;
  EXPECT_EQ(std::get<Route>(route("GET", "/", false, "")), Route::kPage);
  EXPECT_EQ(std::get<Route>(route("HEAD", "/index.html", false, "")), Route::kPage);
  EXPECT_EQ(std::get<Route>(route("GET", "/snapshot.json?x=1", false, "")), Route::kSnapshot);
  EXPECT_EQ(std::get<Route>(route("GET", "/ws", true, "")), Route::kWebSocket);
  EXPECT_EQ(status(route("GET", "/ws", false, "")), 426u);
  EXPECT_EQ(status(route("GET", "/other", false, "")), 404u);
  EXPECT_EQ(status(route("GET", "", false, "")), 404u);
  EXPECT_EQ(status(route("POST", "/", false, "")), 405u);
  EXPECT_EQ(status(route("get", "/", false, "")), 405u);
  EXPECT_EQ(status(route("GET", "/", false, "k")), 401u);
  EXPECT_EQ(status(route("GET", "/?token=K", false, "k")), 401u);
  EXPECT_EQ(status(route("GET", "/?token=k", false, "k")), 200u);
  // The token is checked before the upgrade: no WebSocket without it.
  EXPECT_EQ(status(route("GET", "/ws", true, "k")), 401u);
  EXPECT_EQ(status(route("GET", "/ws?token=k", true, "k")), 200u);
}

TEST(RequestRouting, OnLoopbackOnlyLocalhostNamesAndPages) {
  const auto ask = [](const std::string& host, const std::string& origin) {
    return status_of(monitor::route_request("GET", "/ws", true, "", {host, origin, true}));
  };
  EXPECT_EQ(ask("127.0.0.1:8088", ""), 200u);
  EXPECT_EQ(ask("localhost:9000", "http://localhost:9000"), 200u);  // through an SSH tunnel
  EXPECT_EQ(ask("[::1]:8088", "http://[::1]:8088"), 200u);
  EXPECT_EQ(ask("", ""), 200u);                                   // HTTP/1.0, no Host
  EXPECT_EQ(ask("evil.example:8088", ""), 403u);                  // a rebound DNS name
  EXPECT_EQ(ask("127.0.0.1:8088", "http://evil.example"), 403u);  // a page elsewhere
  EXPECT_EQ(ask("127.0.0.1:8088", "null"), 403u);
}

TEST(RequestRouting, BeyondLoopbackOnlyTheSameOrigin) {
  const auto ask = [](const std::string& host, const std::string& origin) {
    return status_of(
        monitor::route_request("GET", "/ws?token=t", true, "t", {host, origin, false}));
  };
  EXPECT_EQ(ask("capture.lan:8088", ""), 200u);
  EXPECT_EQ(ask("capture.lan:8088", "http://capture.lan:8088"), 200u);
  EXPECT_EQ(ask("capture.lan:8088", "http://evil.example"), 403u);
}

}  // namespace
