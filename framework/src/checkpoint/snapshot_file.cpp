#include "checkpoint/snapshot_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "driftflow/state_buffer.hpp"
#include "results/sha256.hpp"

namespace driftflow::checkpoint {
namespace fs = std::filesystem;
namespace {

constexpr std::string_view kMagic = "driftflow checkpoint 1\n";
constexpr std::size_t kDigestChars = 64;

std::string_view as_text(const std::vector<std::byte>& bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

std::vector<std::byte> body_of(const Snapshot& snapshot) {
  StateBuffer out;
  out.text(snapshot.graph_sha256);
  out.text(snapshot.run_id);
  out.value<std::uint64_t>(snapshot.id);
  out.value<std::uint8_t>(snapshot.finished ? 1 : 0);
  out.value<std::uint64_t>(snapshot.nodes.size());
  for (const auto& node : snapshot.nodes) {
    out.text(node.name);
    out.text(node.plugin);
    out.text(node.version);
    out.values(node.state);
  }
  return out.take();
}

void write_all(int fd, std::string_view bytes, const fs::path& file) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw std::runtime_error("cannot write " + file.string() + ": " + std::strerror(errno));
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

void sync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_snapshot(const fs::path& dir, const Snapshot& snapshot) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  const auto body = body_of(snapshot);
  const std::string digest = results::sha256_of_text(as_text(body));
  const fs::path file = dir / kFileName;
  const fs::path temp = dir / (std::string(kFileName) + ".tmp");
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error("cannot create " + temp.string() + ": " + std::strerror(errno));
  try {
    write_all(fd, kMagic, temp);
    write_all(fd, as_text(body), temp);
    write_all(fd, digest, temp);
    if (::fsync(fd) != 0) {
      throw std::runtime_error("cannot sync " + temp.string() + ": " + std::strerror(errno));
    }
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  if (::rename(temp.c_str(), file.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + temp.string() + ": " + std::strerror(errno));
  }
  sync_dir(dir);
}

std::optional<Snapshot> read_snapshot(const fs::path& dir) {
  const fs::path file = dir / kFileName;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    if (!fs::exists(file)) return std::nullopt;
    throw std::runtime_error("cannot read " + file.string());
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto damaged = [&](const std::string& why) {
    return std::runtime_error(file.string() + " is not a usable checkpoint: " + why);
  };
  if (text.size() < kMagic.size() + kDigestChars || text.compare(0, kMagic.size(), kMagic) != 0) {
    throw damaged("it does not begin with \"" + std::string(kMagic.substr(0, kMagic.size() - 1)) +
                  "\"");
  }
  const std::string_view body(text.data() + kMagic.size(),
                              text.size() - kMagic.size() - kDigestChars);
  if (results::sha256_of_text(body) != text.substr(text.size() - kDigestChars)) {
    throw damaged("its SHA-256 does not match its contents (the file is damaged)");
  }
  StateBytesReader reader(std::as_bytes(std::span(body.data(), body.size())));
  Snapshot snapshot;
  try {
    snapshot.graph_sha256 = reader.text();
    snapshot.run_id = reader.text();
    snapshot.id = reader.value<std::uint64_t>();
    snapshot.finished = reader.value<std::uint8_t>() != 0;
    const auto nodes = reader.value<std::uint64_t>();
    for (std::uint64_t k = 0; k < nodes; ++k) {
      NodeState node;
      node.name = reader.text();
      node.plugin = reader.text();
      node.version = reader.text();
      node.state = reader.values<std::byte>();
      snapshot.nodes.push_back(std::move(node));
    }
  } catch (const std::runtime_error& e) {
    throw damaged(e.what());
  }
  if (reader.remaining() != 0) throw damaged("it has bytes after its last node");
  return snapshot;
}

}  // namespace driftflow::checkpoint
