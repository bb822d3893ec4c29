#pragma once
// In-memory StateWriter / StateReader: what the engine hands a node's
// save() and restore(), and what a plugin's own tests use to check that
// save, restore and the rest of the input give an uninterrupted run's output.
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "driftflow/state.hpp"

namespace driftflow {

class StateBuffer final : public StateWriter {
 public:
  void write(std::span<const std::byte> bytes) override {
    bytes_.insert(bytes_.end(), bytes.begin(), bytes.end());
  }
  const std::vector<std::byte>& bytes() const { return bytes_; }
  std::vector<std::byte> take() { return std::move(bytes_); }

 private:
  std::vector<std::byte> bytes_;
};

class StateBytesReader final : public StateReader {
 public:
  explicit StateBytesReader(std::span<const std::byte> bytes) : bytes_(bytes) {}
  void read(std::span<std::byte> out) override {
    if (out.size() > bytes_.size() - at_) {
      throw std::runtime_error("saved state ends after " + std::to_string(bytes_.size()) +
                               " bytes; " + std::to_string(at_ + out.size()) + " were needed");
    }
    if (!out.empty()) std::memcpy(out.data(), bytes_.data() + at_, out.size());
    at_ += out.size();
  }
  std::size_t remaining() const override { return bytes_.size() - at_; }

 private:
  std::span<const std::byte> bytes_;
  std::size_t at_ = 0;
};

}  // namespace driftflow
