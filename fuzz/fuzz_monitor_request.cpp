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
  boost::beast::error_code ec;
  parser.put(boost::asio::buffer(data, size), ec);
  if (ec || !parser.is_done()) return 0;
  const auto& request = parser.get();
  const std::string target(request.target());
  const std::string method(request.method_string());
  for (const std::string token : {"", "s3cret"}) {
    const auto decision =
        monitor::route_request(method, target, boost::beast::websocket::is_upgrade(request), token);
    if (const auto* refusal = std::get_if<monitor::Refusal>(&decision)) {
      if (refusal->status < 400 || refusal->status > 499 || refusal->text.empty()) std::abort();
    } else if (!token.empty() && monitor::query_value(target, "token") != token) {
      std::abort();
    } else if (loopback && !callers.host.empty() && callers.host.rfind("localhost", 0) != 0 &&
               callers.host.rfind("127.", 0) != 0 && callers.host.rfind("[::1]", 0) != 0 &&
               callers.host.rfind("::1", 0) != 0) {
      std::abort();  // served a request that named another host
    }
  }
}
return 0;
}
