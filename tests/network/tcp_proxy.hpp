#pragma once
// A TCP forwarder the test controls, standing for the network link between
// two driftflow processes: it listens on an ephemeral 127.0.0.1 port and
// forwards every connection to a target port. cut() resets every proxied
// connection and refuses new ones (accept, then reset) until restore().
#include <atomic>
#include <cstdint>
#include <thread>

namespace nettest {

class TcpProxy {
 public:
  explicit TcpProxy(std::uint16_t target_port);
  ~TcpProxy();
  TcpProxy(const TcpProxy&) = delete;
  TcpProxy& operator=(const TcpProxy&) = delete;

  std::uint16_t port() const { return port_; }

  // Cuts the link once `down_bytes` have been forwarded towards the
  // connecting side and the connecting side has written something after
  // that (for a receiver: an acknowledgement, so it surely holds data);
  // in between, nothing more is forwarded towards it. The proxy thread
  // itself cuts, so the cut lands within a chunk (64 KiB) of that count.
  void cut_after(std::uint64_t down_bytes);
  void cut() { cut_after(0); }
  void restore() { refusing_ = false; }

  int cuts() const { return cuts_; }
  int accepted() const { return accepted_; }
  std::uint64_t down_bytes() const { return down_; }

 private:
  void run();

  std::uint16_t target_;
  std::uint16_t port_ = 0;
  int listen_fd_ = -1;
  std::atomic<bool> stop_{false};
  std::atomic<bool> refusing_{false};
  std::atomic<bool> armed_{false};
  std::atomic<std::uint64_t> cut_at_{0};
  std::atomic<int> cuts_{0};
  std::atomic<int> accepted_{0};
  std::atomic<std::uint64_t> down_{0};
  std::atomic<std::uint64_t> up_{0};
  std::thread thread_;
};

}  // namespace nettest
