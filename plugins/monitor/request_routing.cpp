#include "request_routing.hpp"

#include <algorithm>
#include <boost/asio/ip/address.hpp>

namespace monitor {
namespace {

bool same_token(const std::string& given, const std::string& expected) {
  // Compares every byte whatever the first difference, so the time taken
  // does not tell how much of a guess was right.
  if (given.size() != expected.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < given.size(); ++i) {
    difference |= static_cast<unsigned char>(given[i] ^ expected[i]);
  }
  return difference == 0;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// The authority of an Origin ("http://host:port"); empty for "null" and
// other schemes.
std::string origin_authority(const std::string& origin) {
  for (const std::string scheme : {"http://", "https://"}) {
    if (origin.rfind(scheme, 0) == 0) {
      const std::string rest = origin.substr(scheme.size());
      return rest.substr(0, rest.find('/'));
    }
  }
  return {};
}

std::string percent_decoded(const std::string& raw) {
  std::string value;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] == '%' && i + 2 < raw.size() && hex_digit(raw[i + 1]) >= 0 &&
        hex_digit(raw[i + 2]) >= 0) {
      value += static_cast<char>(hex_digit(raw[i + 1]) * 16 + hex_digit(raw[i + 2]));
      i += 2;
    } else {
      value += raw[i] == '+' ? ' ' : raw[i];
    }
  }
  return value;
}

}  // namespace

std::string target_path(const std::string& target) { return target.substr(0, target.find('?')); }

std::string query_value(const std::string& target, const std::string& key) {
  const auto question = target.find('?');
  if (question == std::string::npos) return {};
  std::size_t at = question + 1;
  while (at <= target.size()) {
    const auto end = std::min(target.find('&', at), target.size());
    const std::string pair = target.substr(at, end - at);
    const auto equals = pair.find('=');
    if (equals != std::string::npos && pair.compare(0, equals, key) == 0) {
      return percent_decoded(pair.substr(equals + 1));
    }
    at = end + 1;
  }
  return {};
}

std::string host_of(const std::string& authority) {
  if (!authority.empty() && authority.front() == '[') {
    const auto close = authority.find(']');
    return close == std::string::npos ? authority : authority.substr(0, close + 1);
  }
  return authority.substr(0, authority.rfind(':'));
}

bool is_loopback(const std::string& host) {
  if (host == "localhost") return true;
  const std::string bare = host.size() > 2 && host.front() == '[' && host.back() == ']'
                               ? host.substr(1, host.size() - 2)
                               : host;
  boost::system::error_code ec;
  const auto address = boost::asio::ip::make_address(bare, ec);
  return !ec && address.is_loopback();
}

Decision route_request(std::string_view method, const std::string& target, bool websocket_upgrade,
                       const std::string& token, const Callers& callers) {
  const std::string path = target_path(target);
  Route route;
  if (path == "/" || path == "/index.html") {
    route = Route::kPage;
  } else if (path == "/snapshot.json") {
    route = Route::kSnapshot;
  } else if (path == "/ws") {
    route = Route::kWebSocket;
  } else {
    return Refusal{404, "not found: " + path + "\n"};
  }
  if (method != "GET" && method != "HEAD") return Refusal{405, "only GET is served\n"};
  if (callers.bound_to_loopback && !callers.host.empty() && !is_loopback(host_of(callers.host))) {
    return Refusal{403, "this monitor answers requests for localhost only (Host: " +
                            callers.host.substr(0, 100) + ")\n"};
  }
  if (!callers.origin.empty()) {
    const std::string from = origin_authority(callers.origin);
    const bool allowed = callers.bound_to_loopback ? is_loopback(host_of(from))
                                                   : !from.empty() && from == callers.host;
    if (!allowed) {
      return Refusal{403, "pages of another origin may not read this monitor (Origin: " +
                              callers.origin.substr(0, 100) + ")\n"};
    }
  }
  if (!token.empty() && !same_token(query_value(target, "token"), token)) {
    return Refusal{401, "this monitor needs the token printed at its start: ?token=...\n"};
  }
  if (route == Route::kWebSocket && !websocket_upgrade) {
    return Refusal{426, "a WebSocket upgrade is expected here\n"};
  }
  return route;
}

}  // namespace monitor
