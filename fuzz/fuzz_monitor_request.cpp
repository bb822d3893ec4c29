// Fuzz target: a request to the monitor's web server (docs/monitor.md), as
// its sessions read one: Beast's parser with the server's limits, then the
// routing (path, method, Host and Origin, token, upgrade), which is ours.
// Whatever the bytes, the routing answers a route or a 4xx; a request that
// reaches a route carried exactly the token where one is required, and
// named a loopback host where the server is bound to loopback.
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "request_routing.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace http = boost::beast::http;
  http::request_parser<http::string_body> parser;
  parser.header_limit(8192);  // ServerOptions::max_header_bytes
  parser.body_limit(1024);    // kMaxBodyBytes in http_server.cpp
  parser.eager(true);
  boost::beast::error_code ec;
  std::size_t used = 0;
  while (used < size && !parser.is_done()) {
    const std::size_t n = parser.put(boost::asio::buffer(data + used, size - used), ec);
    if (ec || n == 0) break;
    used += n;
  }
  if (ec || !parser.is_done()) return 0;
  const auto& request = parser.get();
  monitor::Callers callers;
  callers.host = std::string(request[http::field::host]);
  callers.origin = std::string(request[http::field::origin]);
  const std::string target(request.target());
  const std::string method(request.method_string());
  const bool upgrade = boost::beast::websocket::is_upgrade(request);
  for (const bool loopback : {true, false}) {
    callers.bound_to_loopback = loopback;
    for (const std::string token : {"", "s3cret"}) {
      const auto decision = monitor::route_request(method, target, upgrade, token, callers);
      if (const auto* refusal = std::get_if<monitor::Refusal>(&decision)) {
        if (refusal->status < 400 || refusal->status > 499 || refusal->text.empty()) std::abort();
        continue;
      }
      // Served: with a token required, it carried that token; bound to
      // loopback, it named a loopback host (or none).
      if (!token.empty() && monitor::query_value(target, "token") != token) std::abort();
      if (loopback && !callers.host.empty() &&
          !monitor::is_loopback(monitor::host_of(callers.host))) {
        std::abort();
      }
    }
  }
  return 0;
}
