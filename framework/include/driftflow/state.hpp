#pragma once
// A node's saved state, for checkpoints (docs/checkpoint.md): bytes the node
// writes and reads back itself. The helpers write plain values and
// length-prefixed runs of them in the host's byte order; a checkpoint is
// read back on the machine (and build) that wrote it, and the engine
// refuses one written by another version of the plugin.
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace driftflow {

class StateWriter {
 public:
  virtual ~StateWriter() = default;
  virtual void write(std::span<const std::byte> bytes) = 0;

  template <class T>
  requires std::is_trivially_copyable_v<T>
  void value(const T& v) { write(std::as_bytes(std::span<const T, 1>(&v, 1))); }
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void values(std::span<const T> run) {
    value<std::uint64_t>(run.size());
    write(std::as_bytes(run));
  }
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void values(const std::vector<T>& run) { values(std::span<const T>(run)); }
  void text(const std::string& s) { values(std::span<const char>(s.data(), s.size())); }
};

class StateReader {
 public:
  virtual ~StateReader() = default;
  // Exactly `bytes.size()` bytes, or throws std::runtime_error.
  virtual void read(std::span<std::byte> bytes) = 0;
  // Bytes left in this node's state.
  virtual std::size_t remaining() const = 0;

  template <class T>
  requires std::is_trivially_copyable_v<T> T value() {
    T v;
    read(std::as_writable_bytes(std::span<T, 1>(&v, 1)));
    return v;
  }
  template <class T>
  requires std::is_trivially_copyable_v<T> std::vector<T> values() {
    const auto count = value<std::uint64_t>();
    // A damaged state must not make a huge allocation before the read fails.
    if (count > remaining() / sizeof(T)) {
      throw std::runtime_error("saved state is shorter than the " + std::to_string(count) +
                               " values it announces");
    }
    std::vector<T> run(static_cast<std::size_t>(count));
    read(std::as_writable_bytes(std::span<T>(run)));
    return run;
  }
  std::string text() {
    const auto chars = values<char>();
    return std::string(chars.begin(), chars.end());
  }
};

}  // namespace driftflow
