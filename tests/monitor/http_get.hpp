#pragma once
// A blocking HTTP exchange for the monitor tests: raw bytes out, the
// answer's status and body back (status 0 and the error when none came).
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <string>
#include <utility>

namespace monitor_test {

inline std::pair<unsigned, std::string> send_raw(unsigned short port, const std::string& raw) {
  namespace net = boost::asio;
  boost::asio::io_context io;
  net::ip::tcp::socket socket(io);
  boost::beast::error_code ec;
  socket.connect({net::ip::make_address("127.0.0.1"), port}, ec);
  if (ec) return {0, ec.message()};
  net::write(socket, net::buffer(raw), ec);
  boost::beast::flat_buffer buffer;
  boost::beast::http::response<boost::beast::http::string_body> response;
  boost::beast::http::read(socket, buffer, response, ec);
  if (ec) return {0, ec.message()};
  return {response.result_int(), response.body()};
}

inline std::pair<unsigned, std::string> get(unsigned short port, const std::string& target) {
  return send_raw(port,
                  "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
}

}  // namespace monitor_test
