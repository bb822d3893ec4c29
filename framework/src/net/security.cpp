#include "net/security.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "driftflow/run_thread.hpp"

namespace driftflow::net {
namespace {

// A folder given where a key file belongs (`keys` for `keys/host.key`).
void refuse_folder(const std::filesystem::path& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw std::runtime_error(path.string() + " is a folder, not a key file (driftflow keygen " +
                             "NAME writes NAME.key and NAME.pub)");
  }
}

std::string key_from_file(const std::filesystem::path& path, const std::string& name) {
  refuse_folder(path);
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open key file " + path.string());
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto at = line.find(name);
    if (at == std::string::npos) continue;
    const auto open = line.find('"', at);
    const auto close = open == std::string::npos ? open : line.find('"', open + 1);
    if (close == std::string::npos) {
      throw std::runtime_error(path.string() + ":" + std::to_string(number) + ": " + name +
                               " needs a quoted value");
    }
    std::string key = line.substr(open + 1, close - open - 1);
    std::uint8_t binary[32];
    if (key.size() != 40 || zmq_z85_decode(binary, key.c_str()) == nullptr) {
      throw std::runtime_error(path.string() + ":" + std::to_string(number) + ": " + name +
                               " is not a 40-character Z85 CURVE key");
    }
    return key;
  }
  throw std::runtime_error(path.string() + ": no " + name + " line (write keys with " +
                           "`driftflow keygen NAME`)");
}

std::string binary_key(const std::string& z85) {
  std::string out(32, '\0');
  zmq_z85_decode(reinterpret_cast<std::uint8_t*>(out.data()), z85.c_str());
  return out;
}

}  // namespace

KeyPair generate_key_pair() {
  char public_key[41] = {};
  char secret_key[41] = {};
  if (zmq_curve_keypair(public_key, secret_key) != 0) {
    throw std::runtime_error(
        "cannot make a CURVE key pair: " + std::string(zmq_strerror(zmq_errno())) +
        " (libzmq built without libsodium?)");
  }
  return {public_key, secret_key};
}

std::pair<std::filesystem::path, std::filesystem::path> write_key_pair(
    const std::filesystem::path& stem) {
  const std::filesystem::path secret = stem.string() + ".key";
  const std::filesystem::path pub = stem.string() + ".pub";
  for (const auto& path : {secret, pub}) {
    if (std::filesystem::exists(path)) {
      throw std::runtime_error(path.string() + " exists; not overwriting a key");
    }
  }
  const KeyPair keys = generate_key_pair();
  {
    // Created 0600 before anything secret is written into it.
    const mode_t old_mask = umask(077);
    std::ofstream out(secret);
    umask(old_mask);
    if (!out) throw std::runtime_error("cannot write " + secret.string());
    out << "# driftflow CURVE key pair: keep this file private\n"
        << "public-key = \"" << keys.public_key << "\"\n"
        << "secret-key = \"" << keys.secret_key << "\"\n";
    if (!out) throw std::runtime_error("cannot write " + secret.string());
  }
  std::filesystem::permissions(
      secret, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  std::ofstream out(pub);
  out << "# driftflow CURVE public key: give this to the peers that must trust us\n"
      << "public-key = \"" << keys.public_key << "\"\n";
  if (!out) throw std::runtime_error("cannot write " + pub.string());
  return {secret, pub};
}

KeyPair read_secret_key_file(const std::filesystem::path& path) {
  refuse_folder(path);  // before its mode, which a folder's would fail
  // A public key file given for the secret one: said as that, before its
  // mode (a .pub file is open to others on purpose).
  {
    std::ifstream in(path);
    bool public_line = false, secret_line = false;
    for (std::string line; std::getline(in, line);) {
      public_line = public_line || line.find("public-key") != std::string::npos;
      secret_line = secret_line || line.find("secret-key") != std::string::npos;
    }
    if (in.eof() && public_line && !secret_line) {
      throw std::runtime_error(path.string() +
                               " holds only a public key: a secret_key_file is this host's own "
                               ".key file (driftflow keygen writes both); its .pub goes to the "
                               "peers");
    }
  }
  // As ssh does with a private key: one that others can read or write is
  // no longer secret (or may have been replaced), so it is not used.
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0 && (info.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(info.st_mode & 07777));
    throw std::runtime_error(path.string() + ": the secret key is open to other users (mode " +
                             mode + "); make it private with: chmod 600 " + path.string());
  }
  return {key_from_file(path, "public-key"), key_from_file(path, "secret-key")};
}

std::string read_public_key_file(const std::filesystem::path& path) {
  const std::string key = key_from_file(path, "public-key");
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.find("secret-key") != std::string::npos) {
      throw std::runtime_error(path.string() +
                               " holds a secret key: a trusted_key_file is the peer's public "
                               "key (its .pub file); the .key file stays with its owner");
    }
  }
  return key;
}

ZapHandler::ZapHandler(zmq::context_t& context, std::function<void(const std::string&)> log)
    : socket_(context, zmq::socket_type::rep), log_(std::move(log)) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.bind("inproc://zeromq.zap.01");
}

ZapHandler::~ZapHandler() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ZapHandler::allow(const std::string& domain, const std::string& stream,
                       const std::set<std::string>& public_keys_z85) {
  auto& entry = domains_[domain];
  entry.first = stream;
  for (const auto& key : public_keys_z85) entry.second.insert(binary_key(key));
}

void ZapHandler::start() {
  thread_ = start_run_thread([this] { run(); });
}

// RFC 27 (ZAP): request = version, request id, domain, address, identity,
// mechanism, credentials...; reply = version, request id, status code,
// status text, user id, metadata.
void ZapHandler::run() {
  while (!stop_) {
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(100));
    if ((item.revents & ZMQ_POLLIN) == 0) continue;
    std::vector<zmq::message_t> frames;
    while (true) {
      zmq::message_t frame;
      if (!socket_.recv(frame, zmq::recv_flags::none)) break;
      const bool more = frame.more();
      frames.push_back(std::move(frame));
      if (!more) break;
    }
    if (frames.size() < 6) continue;  // not a ZAP request; REP needs no reply to drop it
    const std::string domain = frames[2].to_string();
    const std::string address = frames[3].to_string();
    const std::string mechanism = frames[5].to_string();
    bool ok = false;
    std::string text;
    const auto it = domains_.find(domain);
    if (it == domains_.end()) {
      // Not one of ours (an insecure socket of this context): let it be.
      ok = mechanism == "NULL";
      text = ok ? "OK" : "unknown domain";
    } else if (mechanism == "CURVE" && frames.size() >= 7 && frames[6].size() == 32) {
      ok = it->second.second.count(frames[6].to_string()) > 0;
      text = ok ? "OK" : "public key not trusted";
      if (!ok) {
        log_("network stream '" + it->second.first + "': refused a peer from " + address +
             ": its public key is not in trusted_key_file");
      }
    } else {
      text = "CURVE required";
      log_("network stream '" + it->second.first + "': refused a peer from " + address +
           ": it does not use CURVE");
    }
    const std::string code = ok ? "200" : "400";
    socket_.send(zmq::buffer(std::string("1.0")), zmq::send_flags::sndmore);
    socket_.send(frames[1], zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(code), zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(text), zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(std::string()), zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(std::string()), zmq::send_flags::none);
  }
}

void configure_security(zmq::socket_t& socket, const StreamConfig& config, ZapHandler* zap) {
  if (!config.secure()) return;
  const KeyPair ours = read_secret_key_file(config.secret_key_file);
  if (config.bind) {
    std::set<std::string> trusted;
    for (const auto& file : config.trusted_key_files) trusted.insert(read_public_key_file(file));
    const std::string domain = "driftflow/" + config.stream;
    zap->allow(domain, config.stream, trusted);
    socket.set(zmq::sockopt::zap_domain, domain);
    socket.set(zmq::sockopt::curve_server, true);
    socket.set(zmq::sockopt::curve_secretkey, ours.secret_key);
  } else {
    socket.set(zmq::sockopt::curve_serverkey, read_public_key_file(config.trusted_key_files[0]));
    socket.set(zmq::sockopt::curve_publickey, ours.public_key);
    socket.set(zmq::sockopt::curve_secretkey, ours.secret_key);
  }
}

}  // namespace driftflow::net
