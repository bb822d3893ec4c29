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
  // One byte, 0 or 1 (StateReader::flag refuses anything else).
  void flag(bool f) { value<std::uint8_t>(f ? 1 : 0); }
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
  // A flag StateWriter::flag wrote: any byte but 0 or 1 is not a state
  // this plugin wrote, and is refused, named `what`, rather than read as true.
  bool flag(const char* what) {
    const auto byte = value<std::uint8_t>();
    if (byte > 1) {
      throw std::runtime_error(std::string("saved state: ") + what + " is " + std::to_string(byte) +
                               ", not 0 or 1");
    }
    return byte == 1;
  }
  // A count of items that each take at least `min_bytes` of the state: more
  // than the remaining bytes can hold is refused before anything is allocated.
  std::uint64_t count(std::size_t min_bytes, const char* what) {
    const auto n = value<std::uint64_t>();
    if (min_bytes > 0 && n > remaining() / min_bytes) {
      throw std::runtime_error("saved state is shorter than the " + std::to_string(n) + " " + what +
                               " it announces");
    }
    return n;
  }
};

}  // namespace driftflow
