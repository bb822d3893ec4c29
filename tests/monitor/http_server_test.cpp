// The monitor's server over real sockets: what it serves, what it refuses
// and with which status, the token, WebSocket pushes, oversized frames,
// and a client that never reads.
#include "http_server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <string>
#include <thread>

#include "http_get.hpp"

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

const std::string kPage = "<!doctype html><title>driftflow monitor</title>";

struct Served {
  explicit Served(std::string token = "",
                  std::chrono::milliseconds refresh = std::chrono::milliseconds(20),
                  std::function<std::string()> snapshot = nullptr,
                  std::chrono::seconds request_timeout = std::chrono::seconds(10)) {
    monitor::ServerOptions options;
    options.host = "127.0.0.1";
    options.port = 0;
    options.token = std::move(token);
    options.refresh = refresh;
    options.request_timeout = request_timeout;
    if (!snapshot) snapshot = [this] { return "{\"tick\":" + std::to_string(++ticks) + "}"; };
    server = std::make_unique<monitor::HttpServer>(options, snapshot, kPage);
  }
  std::atomic<int> ticks{0};
  std::unique_ptr<monitor::HttpServer> server;
};

using monitor_test::get;
using monitor_test::send_raw;

struct WebSocketClient {
  net::io_context io;
  websocket::stream<tcp::socket> ws{io};
  explicit WebSocketClient(unsigned short port, const std::string& target = "/ws") {
    ws.next_layer().connect({net::ip::make_address("127.0.0.1"), port});
    ws.handshake("127.0.0.1", target);
  }
  std::string read() {
    beast::flat_buffer buffer;
    ws.read(buffer);
    return beast::buffers_to_string(buffer.data());
  }
};

TEST(MonitorServer, ServesThePageAndTheSnapshot) {
  Served s;
  const auto page = get(s.server->port(), "/");
  EXPECT_EQ(page.first, 200u);
  EXPECT_EQ(page.second, kPage);
  const auto snapshot = get(s.server->port(), "/snapshot.json");
  EXPECT_EQ(snapshot.first, 200u);
  EXPECT_EQ(snapshot.second.rfind("{\"tick\":", 0), 0u) << snapshot.second;
  EXPECT_EQ(s.server->url(), "http://127.0.0.1:" + std::to_string(s.server->port()) + "/");
}

TEST(MonitorServer, RefusesWhatItDoesNotServe) {
  Served s;
  const unsigned short port = s.server->port();
  EXPECT_EQ(get(port, "/etc/passwd").first, 404u);
  EXPECT_EQ(get(port, "/../").first, 404u);
  EXPECT_EQ(send_raw(port, "POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 2\r\n\r\nab").first,
            405u);
  EXPECT_EQ(send_raw(port, "DELETE /snapshot.json HTTP/1.1\r\nHost: x\r\n\r\n").first, 405u);
  // A plain GET of the WebSocket path, without the upgrade.
  EXPECT_EQ(get(port, "/ws").first, 426u);
  const std::string long_header(20000, 'a');
  EXPECT_EQ(
      send_raw(port, "GET / HTTP/1.1\r\nHost: x\r\nX-Long: " + long_header + "\r\n\r\n").first,
      431u);
  const std::string body(5000, 'b');
  EXPECT_EQ(
      send_raw(port, "GET / HTTP/1.1\r\nHost: x\r\nContent-Length: 5000\r\n\r\n" + body).first,
      413u);
  EXPECT_EQ(send_raw(port, "NONSENSE\r\n\r\n").first, 400u);
  EXPECT_EQ(send_raw(port, "GET / HTTP/1.1\r\nContent-Length: -1\r\n\r\n").first, 400u);
  EXPECT_GE(s.server->stats().requests_refused, 8u);
  // And it still serves.
  EXPECT_EQ(get(port, "/").first, 200u);
}

TEST(MonitorServer, TokenIsRequiredEverywhereWhenSet) {
  Served s("s3cret");
  const unsigned short port = s.server->port();
  EXPECT_EQ(get(port, "/").first, 401u);
  EXPECT_EQ(get(port, "/snapshot.json").first, 401u);
  EXPECT_EQ(get(port, "/?token=s3cre").first, 401u);
  EXPECT_EQ(get(port, "/?token=s3cret").first, 200u);
  EXPECT_EQ(get(port, "/snapshot.json?token=s3cret").first, 200u);
  EXPECT_THROW(WebSocketClient(port, "/ws"), beast::system_error);
  EXPECT_THROW(WebSocketClient(port, "/ws?token=wrong"), beast::system_error);
  WebSocketClient client(port, "/ws?token=s3cret");
  EXPECT_EQ(client.read().rfind("{\"tick\":", 0), 0u);
  EXPECT_NE(s.server->url().find("?token=s3cret"), std::string::npos);
}

TEST(MonitorServer, PushesASnapshotPerRefresh) {
  Served s;
  WebSocketClient client(s.server->port());
  std::string last;
  for (int i = 0; i < 5; ++i) {
    const std::string message = client.read();
    EXPECT_NE(message, last);  // each one a fresh snapshot
    last = message;
  }
  EXPECT_EQ(s.server->stats().clients, 1u);
}

TEST(MonitorServer, OversizedClientFrameClosesWithTooBig) {
  Served s;
  WebSocketClient client(s.server->port());
  // Twice the limit, small enough to leave the client in one write.
  client.ws.write(net::buffer(std::string(8 * 1024, 'x')));
  beast::error_code ec;
  for (int i = 0; i < 1000 && !ec; ++i) {
    beast::flat_buffer buffer;
    client.ws.read(buffer, ec);
  }
  // The server's close frame says why. (The server closes its socket right
  // after it, so the client's reply may fail: the read ends with "closed"
  // or with a broken pipe.)
  EXPECT_TRUE(ec);
  EXPECT_EQ(client.ws.reason().code, websocket::close_code::too_big) << ec.message();
}

TEST(MonitorServer, AClientThatNeverReadsNeitherBlocksNorGrowsTheQueue) {
  // 1 MB snapshots every 5 ms to a client that never reads: its socket
  // fills, and the frames in between are dropped while another client
  // keeps getting updates.
  const std::string big(1 << 20, 'z');
  Served s("", std::chrono::milliseconds(5), [&] { return "\"" + big + "\""; });
  WebSocketClient stuck(s.server->port());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  WebSocketClient reader(s.server->port());
  for (int i = 0; i < 5; ++i) EXPECT_EQ(reader.read().size(), big.size() + 2);
  EXPECT_GT(s.server->stats().frames_dropped, 10u);
  const auto before = std::chrono::steady_clock::now();
  s.server.reset();  // stops though a write to `stuck` is pending
  EXPECT_LT(std::chrono::steady_clock::now() - before, std::chrono::seconds(3));
}

TEST(MonitorServer, HeadAndKeepAlive) {
  Served s;
  net::io_context io;
  tcp::socket socket(io);
  socket.connect({net::ip::make_address("127.0.0.1"), s.server->port()});
  beast::flat_buffer buffer;
  // Two requests on one connection; the HEAD answer has the page's length
  // and no body.
  http::request<http::empty_body> head{http::verb::head, "/", 11};
  head.set(http::field::host, "127.0.0.1");
  http::write(socket, head);
  http::response_parser<http::empty_body> head_answer;
  head_answer.skip(true);  // a HEAD answer has no body, whatever its Content-Length
  http::read(socket, buffer, head_answer);
  EXPECT_EQ(head_answer.get().result_int(), 200u);
  EXPECT_EQ(head_answer.get()[http::field::content_length], std::to_string(kPage.size()));
  http::request<http::empty_body> get{http::verb::get, "/snapshot.json", 11};
  get.set(http::field::host, "127.0.0.1");
  http::write(socket, get);
  http::response<http::string_body> answer;
  http::read(socket, buffer, answer);
  EXPECT_EQ(answer.result_int(), 200u);
  EXPECT_EQ(answer.body().rfind("{\"tick\":", 0), 0u);
  EXPECT_EQ(answer["Content-Security-Policy"].find("default-src 'none'"), 0u);
}

TEST(MonitorServer, ASilentConnectionIsClosed) {
  Served s("", std::chrono::milliseconds(20), nullptr, std::chrono::seconds(1));
  net::io_context io;
  tcp::socket socket(io);
  socket.connect({net::ip::make_address("127.0.0.1"), s.server->port()});
  const auto before = std::chrono::steady_clock::now();
  char byte = 0;
  beast::error_code ec;
  socket.read_some(net::buffer(&byte, 1), ec);  // blocks until the server closes
  EXPECT_TRUE(ec == net::error::eof || ec == net::error::connection_reset) << ec.message();
  EXPECT_GE(std::chrono::steady_clock::now() - before, std::chrono::milliseconds(900));
}

TEST(MonitorServer, ARequestForAnotherHostIsRefused) {
  Served s;
  // A DNS name rebound to 127.0.0.1, and a page elsewhere opening a WebSocket.
  EXPECT_EQ(send_raw(s.server->port(), "GET / HTTP/1.1\r\nHost: evil.example:8088\r\n\r\n").first,
            403u);
  EXPECT_EQ(send_raw(s.server->port(),
                     "GET /snapshot.json HTTP/1.1\r\nHost: 127.0.0.1\r\nOrigin: "
                     "http://evil.example\r\n\r\n")
                .first,
            403u);
}

TEST(MonitorServer, AtMost64ConnectionsAtOnce) {
  Served s;
  net::io_context io;
  std::vector<tcp::socket> open;
  for (int i = 0; i < 64; ++i) {
    open.emplace_back(io);
    open.back().connect({net::ip::make_address("127.0.0.1"), s.server->port()});
  }
  // Each of the 64 is accepted (and would be answered); the 65th is closed
  // unanswered, and once one of the 64 goes, a new one is served again.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(get(s.server->port(), "/").first, 0u);
  open.pop_back();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(get(s.server->port(), "/").first, 200u);
}

TEST(MonitorServer, OnlyHttp1) {
  Served s;
  EXPECT_EQ(send_raw(s.server->port(), "GET / HTTP/2.0\r\nHost: 127.0.0.1\r\n\r\n").first, 400u);
  EXPECT_EQ(send_raw(s.server->port(), "GET / HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n").first, 200u);
}

TEST(MonitorServer, AnAddressInUseIsNamed) {
  Served s;
  monitor::ServerOptions options;
  options.port = s.server->port();
  try {
    monitor::HttpServer second(
        options, [] { return std::string("{}"); }, kPage);
    FAIL() << "a second server bound the same port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(
        std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(options.port)),
        std::string::npos)
        << e.what();
  }
}

}  // namespace
