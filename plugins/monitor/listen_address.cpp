#include "listen_address.hpp"

#include <boost/asio/ip/address.hpp>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace monitor {

ListenAddress parse_listen_address(const std::string& text) {
  ListenAddress address;
  std::string port_text = text;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':') {
      throw std::invalid_argument("'" + text + "' is not [IPV6]:PORT");
    }
    address.host = text.substr(1, close - 1);
    port_text = text.substr(close + 2);
  } else if (const auto colon = text.rfind(':'); colon != std::string::npos) {
    address.host = text.substr(0, colon);
    port_text = text.substr(colon + 1);
    if (address.host.find(':') != std::string::npos) {
      throw std::invalid_argument("'" + text + "': write an IPv6 address as [ADDRESS]:PORT");
    }
  }
  if (address.host.empty()) throw std::invalid_argument("'" + text + "' has no host before ':'");
  if (address.host != "localhost") {
    boost::system::error_code ec;
    boost::asio::ip::make_address(address.host, ec);
    if (ec) {
      throw std::invalid_argument("'" + address.host +
                                  "' is not an IP address (give one, such as 127.0.0.1 or "
                                  "0.0.0.0, or localhost)");
    }
  }
  if (port_text.empty() || port_text.find_first_not_of("0123456789") != std::string::npos ||
      port_text.size() > 5 || std::stoul(port_text) > 65535) {
    throw std::invalid_argument("'" + port_text + "' is not a port (0-65535; 0: any free one)");
  }
  address.port = static_cast<unsigned short>(std::stoul(port_text));
  return address;
}

std::string random_token() {
  std::random_device device;
  std::string token;
  for (int i = 0; i < 4; ++i) {
    char part[9];
    std::snprintf(part, sizeof part, "%08x", static_cast<unsigned>(device()));
    token += part;
  }
  return token;
}

}  // namespace monitor
