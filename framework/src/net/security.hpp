#pragma once
// CURVE security for network streams: key files (written by `driftflow
// keygen`), the socket options of a CURVE server or client, and the ZAP
// handler that lets only listed client keys in. Key material is never
// logged; a refused peer is named by its address only.
#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "net/protocol.hpp"

namespace driftflow::net {

struct KeyPair {
  std::string public_key;  // Z85, 40 characters
  std::string secret_key;
};

KeyPair generate_key_pair();

// Writes STEM.key (both keys, mode 0600) and STEM.pub (public key only);
// refuses to overwrite an existing key. Returns the two paths.
std::pair<std::filesystem::path, std::filesystem::path> write_key_pair(
    const std::filesystem::path& stem);

// `public-key = "..."` / `secret-key = "..."` lines; throws naming the file.
KeyPair read_secret_key_file(const std::filesystem::path& path);
std::string read_public_key_file(const std::filesystem::path& path);

// One per ZeroMQ context: answers ZAP requests on inproc://zeromq.zap.01.
// Each secure bound stream registers its ZAP domain and the client keys
// it trusts; any other CURVE client is refused (and logged by address).
class ZapHandler {
 public:
  ZapHandler(zmq::context_t& context, std::function<void(const std::string&)> log);
  ~ZapHandler();
  void allow(const std::string& domain, const std::string& stream,
             const std::set<std::string>& public_keys_z85);
  void start();

 private:
  void run();
  zmq::socket_t socket_;
  std::function<void(const std::string&)> log_;
  std::map<std::string, std::pair<std::string, std::set<std::string>>> domains_;  // binary keys
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Sets CURVE options on `socket` (server when the stream binds) or does
// nothing for an insecure stream. `zap` must be non-null for a secure bind.
void configure_security(zmq::socket_t& socket, const StreamConfig& config, ZapHandler* zap);

}  // namespace driftflow::net
