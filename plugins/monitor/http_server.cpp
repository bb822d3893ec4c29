#include "http_server.hpp"

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <cstdio>
#include <driftflow/run_thread.hpp>
#include <future>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "request_routing.hpp"

namespace monitor {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

// A GET has no body; a request that sends one gets 413 beyond this.
constexpr std::size_t kMaxBodyBytes = 1024;

}  // namespace

struct HttpServer::State {
  ServerOptions options;
  SnapshotFn snapshot;
  std::string page;
  net::io_context io{1};  // first: destroyed last, after every socket
  tcp::acceptor acceptor{io};
  net::steady_timer timer{io};
  std::thread thread;
  net::steady_timer accept_retry{io};
  unsigned short bound_port = 0;
  bool loopback = true;
  bool stopping = false;         // touched on the server's thread only
  bool stopping_pushes = false;  // after finish(): no more periodic frames

  // Every open connection, HTTP or WebSocket, to close them all at the end
  // and to cap how many there are. The server's thread only.
  struct Connection {
    virtual ~Connection() = default;
    virtual void close() = 0;
  };
  std::vector<std::weak_ptr<Connection>> connections;
  class WebSocketSession;
  std::vector<std::weak_ptr<WebSocketSession>> sockets;  // open WebSockets, for the pushes

  std::atomic<std::size_t> clients{0}, clients_total{0}, frames_sent{0}, frames_dropped{0},
      refused{0};

  void accept_next();
  void tick();
  void close_all();
  // The snapshot, or a JSON error: whatever goes wrong making one must not
  // end the server's thread (and with it the process).
  std::string snapshot_text() {
    try {
      return snapshot();
    } catch (...) {
      return std::string(R"({"error":"the figures could not be formatted"})");
    }
  }
};

class HttpServer::State::WebSocketSession : public Connection,
                                            public std::enable_shared_from_this<WebSocketSession> {
 public:
  WebSocketSession(State& state, beast::tcp_stream stream)
      : state_(state), socket_(std::move(stream)) {}

  void start(http::request<http::string_body> request) {
    state_.connections.push_back(shared_from_this());
    beast::get_lowest_layer(socket_).expires_never();
    // A browser sends nothing of its own: pings keep its silence from
    // counting as an idle connection (Beast closes one after 5 minutes).
    auto timeouts = websocket::stream_base::timeout::suggested(beast::role_type::server);
    timeouts.keep_alive_pings = true;
    socket_.set_option(timeouts);
    socket_.read_message_max(state_.options.max_ws_message_bytes);
    socket_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (ec || self->state_.stopping) return;
      self->state_.sockets.push_back(self);
      ++self->state_.clients;
      ++self->state_.clients_total;
      self->open_ = true;
      self->send(std::make_shared<const std::string>(self->state_.snapshot_text()));
      self->read_next();
    });
  }

  // The latest snapshot replaces one still waiting: a slow client gets
  // fewer frames, never an ever longer queue.
  void send(std::shared_ptr<const std::string> message) {
    if (!open_) return;
    if (writing_) {
      if (next_) ++state_.frames_dropped;
      next_ = std::move(message);
      return;
    }
    writing_ = true;
    socket_.text(true);
    socket_.async_write(net::buffer(*message),
                        [self = shared_from_this(), message](beast::error_code ec, std::size_t) {
                          self->writing_ = false;
                          if (ec) return self->closed();
                          ++self->state_.frames_sent;
                          if (self->next_) return self->send(std::exchange(self->next_, nullptr));
                          if (self->closing_) self->close_gracefully();
                        });
  }

  // The last frame, then a close frame once it is out.
  void send_last(std::shared_ptr<const std::string> message) {
    closing_ = true;
    send(std::move(message));
  }

  void close() override {
    beast::error_code ignored;
    beast::get_lowest_layer(socket_).socket().close(ignored);
  }

 private:
  void read_next() {
    // What a client sends is read and dropped; a message over the limit
    // fails the read and Beast closes with 1009 (message too big).
    socket_.async_read(incoming_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->closed();
      self->incoming_.consume(self->incoming_.size());
      self->read_next();
    });
  }
  void close_gracefully() {
    socket_.async_close({websocket::close_code::going_away, "the graph has ended"},
                        [self = shared_from_this()](beast::error_code) { self->closed(); });
  }
  void closed() {
    if (!open_) return;
    open_ = false;
    --state_.clients;
  }

  State& state_;
  websocket::stream<beast::tcp_stream> socket_;
  beast::flat_buffer incoming_;
  bool open_ = false;
  bool writing_ = false;
  bool closing_ = false;
  std::shared_ptr<const std::string> next_;
};

namespace {

// At most this many connections at once; beyond, a new one is closed
// unanswered, so no client can use up the process's file descriptors.
constexpr std::size_t kMaxConnections = 64;

class HttpSession : public HttpServer::State::Connection,
                    public std::enable_shared_from_this<HttpSession> {
 public:
  using Server = HttpServer::State;
  HttpSession(Server& server, tcp::socket socket) : server_(server), stream_(std::move(socket)) {}

  void read_next() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(server_.options.max_header_bytes));
    parser_->body_limit(kMaxBodyBytes);
    stream_.expires_after(server_.options.request_timeout);
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

 private:
  void on_read(beast::error_code ec) {
    if (server_.stopping) return;
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == net::error::operation_aborted || ec == net::error::connection_reset) {
      return shut();
    }
    if (ec == http::error::header_limit) {
      return refuse(http::status::request_header_fields_too_large, "request header too large\n");
    }
    if (ec == http::error::body_limit) {
      return refuse(http::status::payload_too_large, "request body too large\n");
    }
    if (ec) return refuse(http::status::bad_request, "bad request: " + ec.message() + "\n");
    handle(parser_->release());
  }

  void handle(http::request<http::string_body> request) {
    if (request.version() != 10 && request.version() != 11) {
      return refuse(http::status::bad_request, "HTTP/1.0 or HTTP/1.1 only\n");
    }
    Callers callers;
    callers.host = std::string(request[http::field::host]);
    callers.origin = std::string(request[http::field::origin]);
    callers.bound_to_loopback = server_.loopback;
    const Decision decision = route_request(
        std::string_view(request.method_string().data(), request.method_string().size()),
        std::string(request.target()), websocket::is_upgrade(request), server_.options.token,
        callers);
    if (const auto* refusal = std::get_if<Refusal>(&decision)) {
      return refuse(static_cast<http::status>(refusal->status), refusal->text, request.version());
    }
    const Route route = std::get<Route>(decision);
    if (route == Route::kWebSocket) {
      std::make_shared<Server::WebSocketSession>(server_, std::move(stream_))
          ->start(std::move(request));
      return;
    }
    auto response =
        std::make_shared<http::response<http::string_body>>(http::status::ok, request.version());
    if (route == Route::kSnapshot) {
      response->set(http::field::content_type, "application/json");
      response->body() = server_.snapshot_text();
    } else {
      response->set(http::field::content_type, "text/html; charset=utf-8");
      response->body() = server_.page;
    }
    response->set(http::field::cache_control, "no-store");
    // The page loads nothing from elsewhere; say so to the browser too.
    response->set("Content-Security-Policy",
                  "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
                  "connect-src 'self'; img-src data:");
    response->keep_alive(request.keep_alive());
    response->prepare_payload();
    if (request.method() == http::verb::head) response->body().clear();
    write(response, !request.keep_alive());
  }

  void refuse(http::status status, std::string text, unsigned version = 11) {
    ++server_.refused;
    auto response = std::make_shared<http::response<http::string_body>>(status, version);
    response->set(http::field::content_type, "text/plain; charset=utf-8");
    if (status == http::status::method_not_allowed) response->set(http::field::allow, "GET, HEAD");
    response->body() = std::move(text);
    response->keep_alive(false);
    response->prepare_payload();
    write(response, true);
  }

  void write(const std::shared_ptr<http::response<http::string_body>>& response, bool then_close) {
    http::async_write(
        stream_, *response,
        [self = shared_from_this(), response, then_close](beast::error_code ec, std::size_t) {
          if (ec || then_close) return self->shut();
          self->read_next();
        });
  }

  void shut() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
  }

 public:
  void close() override {
    beast::error_code ignored;
    if (stream_.socket().is_open()) stream_.socket().close(ignored);
  }

 private:
  Server& server_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

}  // namespace

void HttpServer::State::accept_next() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (stopping) return;
    if (ec) {
      // Out of file descriptors, say: try again in a while rather than
      // spinning on the error.
      accept_retry.expires_after(std::chrono::milliseconds(100));
      accept_retry.async_wait([this](beast::error_code wait_ec) {
        if (!wait_ec && !stopping) accept_next();
      });
      return;
    }
    std::erase_if(connections, [](const auto& c) { return c.expired(); });
    if (connections.size() >= kMaxConnections) {
      ++refused;
      beast::error_code ignored;
      socket.close(ignored);
    } else {
      auto session = std::make_shared<HttpSession>(*this, std::move(socket));
      connections.push_back(session);
      session->read_next();
    }
    accept_next();
  });
}

void HttpServer::State::tick() {
  timer.expires_after(options.refresh);
  timer.async_wait([this](beast::error_code ec) {
    if (ec || stopping) return;
    if (stopping_pushes) return tick();
    std::erase_if(sockets, [](const auto& s) { return s.expired(); });
    if (!sockets.empty()) {
      const auto message = std::make_shared<const std::string>(snapshot_text());
      for (const auto& weak : sockets) {
        if (auto socket = weak.lock()) socket->send(message);
      }
    }
    tick();
  });
}

void HttpServer::State::close_all() {
  stopping = true;
  beast::error_code ignored;
  acceptor.close(ignored);
  timer.cancel();
  accept_retry.cancel();
  for (const auto& weak : connections) {
    if (auto connection = weak.lock()) connection->close();
  }
  connections.clear();
  sockets.clear();
}

HttpServer::HttpServer(ServerOptions options, SnapshotFn snapshot, std::string page_html)
    : state_(std::make_shared<State>()) {
  state_->options = std::move(options);
  state_->snapshot = std::move(snapshot);
  state_->page = std::move(page_html);
  const std::string where = state_->options.host + ":" + std::to_string(state_->options.port);
  try {
    const auto address = state_->options.host == "localhost"
                             ? net::ip::make_address("127.0.0.1")
                             : net::ip::make_address(state_->options.host);
    const tcp::endpoint endpoint(address, state_->options.port);
    state_->acceptor.open(endpoint.protocol());
    state_->acceptor.set_option(net::socket_base::reuse_address(true));
    state_->acceptor.bind(endpoint);
    state_->acceptor.listen();
    state_->bound_port = state_->acceptor.local_endpoint().port();
    state_->loopback = is_loopback(state_->options.host);
  } catch (const boost::system::system_error& e) {
    throw std::runtime_error("cannot listen on " + where + ": " + e.code().message());
  }
  state_->accept_next();
  state_->tick();
  // Started from a node's constructor: with the stop signals blocked.
  state_->thread = driftflow::start_run_thread([state = state_.get()] { state->io.run(); });
}

HttpServer::~HttpServer() {
  net::post(state_->io, [state = state_.get()] { state->close_all(); });
  // Closing ends every pending operation, so run() returns; a client stuck
  // mid-handshake cannot hold the graph's exit for more than a second.
  auto done = std::async(std::launch::async, [this] { state_->thread.join(); });
  if (done.wait_for(std::chrono::seconds(1)) != std::future_status::ready) state_->io.stop();
  done.wait();
}

void HttpServer::finish(std::chrono::milliseconds within) {
  net::post(state_->io, [state = state_.get()] {
    state->stopping_pushes = true;
    const auto message = std::make_shared<const std::string>(state->snapshot_text());
    for (const auto& weak : state->sockets) {
      if (auto socket = weak.lock()) socket->send_last(message);
    }
  });
  const auto until = std::chrono::steady_clock::now() + within;
  while (state_->clients.load() > 0 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

unsigned short HttpServer::port() const { return state_->bound_port; }

std::string HttpServer::url() const {
  const std::string& host = state_->options.host;
  const std::string shown = host.find(':') != std::string::npos ? "[" + host + "]" : host;
  std::string token;  // percent-encoded but for the unreserved characters
  for (const unsigned char c : state_->options.token) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      token += static_cast<char>(c);
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      token += hex;
    }
  }
  return "http://" + shown + ":" + std::to_string(port()) + "/" +
         (token.empty() ? "" : "?token=" + token);
}

HttpServer::Stats HttpServer::stats() const {
  Stats s;
  s.clients = state_->clients.load();
  s.clients_total = state_->clients_total.load();
  s.frames_sent = state_->frames_sent.load();
  s.frames_dropped = state_->frames_dropped.load();
  s.requests_refused = state_->refused.load();
  return s;
}

}  // namespace monitor
