#pragma once
// What the monitor's server answers a request, decided from the request
// alone: one of its three routes, or a refusal with its HTTP status. Kept
// apart from the sockets so tests and the fuzz target reach it directly.
#include <string>
#include <string_view>
#include <variant>

namespace monitor {

enum class Route { kPage, kSnapshot, kWebSocket };
struct Refusal {
  unsigned status = 400;
  std::string text;  // the plain-text body
};
using Decision = std::variant<Route, Refusal>;

// Who a request says it is for and from: its Host and Origin headers
// (empty when absent), and whether the server is bound to loopback.
// Bound to loopback, a request must name the host as localhost or a
// loopback address, and an Origin header must be such a page: so neither
// a web page elsewhere (cross-site WebSocket) nor a rebound DNS name can
// read a monitor that has no token. Beyond loopback, a page of another
// origin is refused as well.
struct Callers {
  std::string host;
  std::string origin;
  bool bound_to_loopback = true;
};

// `method` as sent ("GET"); `token` empty when none is asked for.
Decision route_request(std::string_view method, const std::string& target, bool websocket_upgrade,
                       const std::string& token, const Callers& callers);

// True for 127.0.0.0/8, ::1 (bracketed or not) and "localhost".
bool is_loopback(const std::string& host);
// The host of an authority: "host" of "host:port", "[v6]" of "[v6]:port".
std::string host_of(const std::string& authority);

// The value of `key` in a request target's query ("/ws?token=ab" -> "ab"),
// percent-decoded; empty when absent.
std::string query_value(const std::string& target, const std::string& key);
// The path of a request target, without the query.
std::string target_path(const std::string& target);

}  // namespace monitor
