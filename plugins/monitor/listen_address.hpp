#pragma once
// The monitor's `listen` parameter: "PORT", "HOST:PORT" or "[IPV6]:PORT".
#include <string>

namespace monitor {

struct ListenAddress {
  std::string host = "127.0.0.1";
  unsigned short port = 8088;
};

// Throws std::invalid_argument saying what is wrong with `text`.
ListenAddress parse_listen_address(const std::string& text);

// 128 random bits as 32 hex digits, for the token of a monitor bound
// beyond loopback.
std::string random_token();

}  // namespace monitor
