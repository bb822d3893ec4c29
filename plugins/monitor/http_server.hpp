#pragma once
// The monitor's web server: one page, a JSON snapshot and a WebSocket that
// pushes the snapshot every refresh, on a thread of its own (Boost.Beast
// over Boost.Asio). The graph never waits for it: a snapshot is taken when
// the server asks, and a client that cannot keep up gets the latest
// snapshot once its previous one is sent, the ones in between are dropped.
//
//   GET /               the page (HTML, JS and SVG from memory)
//   GET /snapshot.json  the current snapshot
//   GET /ws             WebSocket: one text message per refresh
// With a token (required when bound beyond loopback), every request needs
// ?token=TOKEN; the page passes its own on to the WebSocket.
#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "request_routing.hpp"

namespace monitor {

struct ServerOptions {
  std::string host = "127.0.0.1";
  unsigned short port = 8088;  // 0: any free port (port() tells which)
  std::string token;           // empty: none asked for
  std::chrono::milliseconds refresh{250};
  std::size_t max_header_bytes = 8192;
  std::size_t max_ws_message_bytes = 4096;  // what a client may send; the server ignores it
  std::chrono::seconds request_timeout{10};
};

// The snapshot to send, as JSON text; called on the server's thread.
using SnapshotFn = std::function<std::string()>;

class HttpServer {
 public:
  // Binds and starts serving; throws std::runtime_error naming the address
  // when it cannot listen.
  HttpServer(ServerOptions options, SnapshotFn snapshot, std::string page_html);
  ~HttpServer();  // stops and joins
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Sends every viewer the snapshot as it is now and closes its WebSocket
  // once that is sent ("going away: the graph has ended"), waiting at most
  // `within` for slow ones. The page then shows the final figures.
  void finish(std::chrono::milliseconds within);

  unsigned short port() const;
  // The address to open in a browser, with the token when there is one.
  std::string url() const;

  struct Stats {
    std::size_t clients = 0;        // WebSockets open now
    std::size_t clients_total = 0;  // WebSockets accepted so far
    std::size_t frames_sent = 0;
    std::size_t frames_dropped = 0;    // skipped for a client still sending the previous one
    std::size_t requests_refused = 0;  // 4xx answers
  };
  Stats stats() const;

  struct State;  // the server's thread's own (http_server.cpp)

 private:
  std::shared_ptr<State> state_;
};

}  // namespace monitor
