#include "tcp_proxy.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <list>
#include <stdexcept>
#include <string>
#include <vector>

namespace nettest {
namespace {

// Close with SO_LINGER 0: the peer sees a reset, like a link that died,
// not an orderly goodbye.
void reset_close(int fd) {
  if (fd < 0) return;
  linger l{1, 0};
  setsockopt(fd, SOL_SOCKET, SO_LINGER, &l, sizeof l);
  close(fd);
}

void set_nonblocking(int fd) { fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK); }
void set_blocking(int fd) {
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  timeval t{1, 0};  // a peer that reads nothing must not hold the proxy
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &t, sizeof t);
}

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

// One proxied connection: bytes not yet written to the other side wait in
// a buffer, and that side is not read again until the buffer is empty.
struct Connection {
  int client = -1;  // the connecting peer (accepted here)
  int server = -1;  // our connection to the target
  std::vector<char> to_server, to_client;
  std::size_t to_server_at = 0, to_client_at = 0;
};

// Writes what is pending; false when the connection is dead.
bool flush(int fd, std::vector<char>& pending, std::size_t& at, std::atomic<std::uint64_t>& count) {
  while (at < pending.size()) {
    const ssize_t n = send(fd, pending.data() + at, pending.size() - at, MSG_NOSIGNAL);
    if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    at += static_cast<std::size_t>(n);
    count += static_cast<std::uint64_t>(n);
  }
  pending.clear();
  at = 0;
  return true;
}

// Reads one chunk into `pending`; false at end of file or error.
bool fill(int fd, std::vector<char>& pending) {
  if (!pending.empty()) return true;  // the other side has not taken the last chunk yet
  pending.resize(1 << 16);
  const ssize_t n = recv(fd, pending.data(), pending.size(), 0);
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
    pending.clear();
    return true;
  }
  if (n <= 0) {
    pending.clear();
    return false;
  }
  pending.resize(static_cast<std::size_t>(n));
  return true;
}

}  // namespace

TcpProxy::TcpProxy(std::uint16_t target_port) : target_(target_port) {
  listen_fd_ = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  sockaddr_in a = loopback(0);
  if (listen_fd_ < 0 || bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      listen(listen_fd_, 16) != 0) {
    throw std::runtime_error("proxy: cannot listen on 127.0.0.1");
  }
  socklen_t len = sizeof a;
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
  thread_ = std::thread([this] { run(); });
}

TcpProxy::~TcpProxy() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  close(listen_fd_);
}

void TcpProxy::cut_after(std::uint64_t down_bytes) {
  cut_at_ = down_bytes;
  armed_ = true;
}

void TcpProxy::run() {
  std::list<Connection> connections;
  std::vector<pollfd> fds;
  std::uint64_t up_mark = 0;
  bool crossed = false;
  auto drop_all = [&] {
    for (auto& c : connections) {
      reset_close(c.client);
      reset_close(c.server);
    }
    connections.clear();
  };
  while (!stop_) {
    if (armed_) {
      if (!crossed && down_ >= cut_at_) {
        crossed = true;
        up_mark = up_;
      }
      if (crossed && (cut_at_ == 0 || up_ > up_mark)) {
        refusing_ = true;
        drop_all();
        armed_ = false;
        crossed = false;
        ++cuts_;
      }
    }
    // Past the threshold, nothing more is read from the sender until the
    // cut: the receiver's next acknowledgement may take a while (a loaded
    // machine, a sanitizer), and a link that went on carrying data until
    // then could pass the whole stream before the cut it was to cut.
    const bool hold_down = armed_ && crossed;
    fds.clear();
    fds.push_back({listen_fd_, POLLIN, 0});
    for (auto& c : connections) {
      fds.push_back({c.client,
                     static_cast<short>((c.to_server.empty() ? POLLIN : 0) |
                                        (c.to_client.empty() ? 0 : POLLOUT)),
                     0});
      fds.push_back({c.server,
                     static_cast<short>((c.to_client.empty() && !hold_down ? POLLIN : 0) |
                                        (c.to_server.empty() ? 0 : POLLOUT)),
                     0});
    }
    if (poll(fds.data(), fds.size(), 5) <= 0) continue;
    std::size_t i = 1;
    for (auto it = connections.begin(); it != connections.end(); i += 2) {
      Connection& c = *it;
      const short ce = fds[i].revents, se = fds[i + 1].revents;
      bool alive = true;
      if (ce & (POLLIN | POLLHUP | POLLERR)) {
        alive = fill(c.client, c.to_server) && flush(c.server, c.to_server, c.to_server_at, up_);
      }
      if (alive && !hold_down && (se & (POLLIN | POLLHUP | POLLERR))) {
        alive = fill(c.server, c.to_client) && flush(c.client, c.to_client, c.to_client_at, down_);
      }
      if (alive && (ce & POLLOUT)) alive = flush(c.client, c.to_client, c.to_client_at, down_);
      if (alive && (se & POLLOUT)) alive = flush(c.server, c.to_server, c.to_server_at, up_);
      if (alive) {
        ++it;
      } else {
        // One side closed: hand on what it sent last (a final acknowledgement)
        // and close the other side in order. Only cut() resets: a reset
        // makes the kernel discard unread bytes, which no live link does.
        set_blocking(c.client);
        set_blocking(c.server);
        flush(c.server, c.to_server, c.to_server_at, up_);
        flush(c.client, c.to_client, c.to_client_at, down_);
        close(c.client);
        close(c.server);
        it = connections.erase(it);
      }
    }
    if (fds[0].revents & POLLIN) {
      const int client = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (client < 0) continue;
      if (refusing_) {
        reset_close(client);
        continue;
      }
      const int server = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
      sockaddr_in a = loopback(target_);
      if (server < 0 || connect(server, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        reset_close(server);
        reset_close(client);
        continue;
      }
      set_nonblocking(client);
      set_nonblocking(server);
      connections.push_back(Connection{client, server, {}, {}, 0, 0});
      ++accepted_;
    }
  }
  drop_all();
}

}  // namespace nettest
