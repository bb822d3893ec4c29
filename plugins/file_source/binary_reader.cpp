#include "binary_reader.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <type_traits>

namespace driftflow::file_source {
namespace {

template <class Float, class Bits>
double decode_le(const unsigned char* bytes) {
  Bits bits = 0;
  for (std::size_t i = 0; i < sizeof(Bits); ++i) bits |= static_cast<Bits>(bytes[i]) << (8 * i);
  return static_cast<double>(std::bit_cast<Float>(bits));
}

}  // namespace

BinaryReader::BinaryReader(const std::string& path, SampleFormat format, std::size_t channels)
    : in_(path, std::ios::binary),
      path_(path),
      format_(format),
      channels_(channels),
      width_(format == SampleFormat::kFloat32 ? 4 : 8) {
  if (!in_) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  if (channels_ == 0) throw std::invalid_argument(path + ": channels must be at least 1");
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot read size: " + ec.message());
  const std::size_t sample_bytes = width_ * channels_;
  if (size % sample_bytes != 0) {
    throw std::runtime_error(
        path + ": " + std::to_string(size) + " bytes is not a whole number of " +
        (format == SampleFormat::kFloat32 ? "f32" : "f64") + " samples of " +
        std::to_string(channels_) + " channel(s) (" + std::to_string(sample_bytes) +
        " bytes each); " + std::to_string(size % sample_bytes) +
        " bytes left over: truncated file?");
  }
  total_samples_ = size / sample_bytes;
}

void BinaryReader::seek(std::uint64_t sample) {
  if (sample > total_samples_) {
    throw std::runtime_error(path_ + ": cannot go on from sample " + std::to_string(sample) +
                             ": the file has " + std::to_string(total_samples_));
  }
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(sample * sample_bytes()));
  if (!in_) throw std::runtime_error(path_ + ": cannot seek to sample " + std::to_string(sample));
  floats_.clear();  // the chunk read before is not the one there
  doubles_.clear();
  chunk_first_ = 0;
  read_samples_ = sample;
}

template <class Float>
std::size_t BinaryReader::read_chunked(std::vector<Float>& chunk, std::span<double> out) {
  constexpr std::size_t kChunkBytes = 256 * 1024;
  const std::size_t wanted = out.size() / channels_ * channels_;
  std::size_t done = 0;
  while (done < wanted) {
    if (chunk_first_ == chunk.size()) {
      const std::size_t sample_bytes = width_ * channels_;
      const std::size_t samples = std::max<std::size_t>(1, kChunkBytes / sample_bytes);
      chunk.resize(samples * channels_);
      in_.read(reinterpret_cast<char*>(chunk.data()),
               static_cast<std::streamsize>(chunk.size() * sizeof(Float)));
      chunk.resize(static_cast<std::size_t>(in_.gcount()) / sample_bytes * channels_);
      chunk_first_ = 0;
      if (chunk.empty()) break;
    }
    const std::size_t take = std::min(wanted - done, chunk.size() - chunk_first_);
    const Float* from = chunk.data() + chunk_first_;
    for (std::size_t i = 0; i < take; ++i) out[done + i] = from[i];
    // Non-finite values stay non-finite when widened: look at the exponent
    // bits in the file's own width (an integer or of compares, which
    // vectorizes where a test on doubles stays scalar).
    using Bits = std::conditional_t<sizeof(Float) == 4, std::uint32_t, std::uint64_t>;
    constexpr Bits kExponent =
        static_cast<Bits>(sizeof(Float) == 4 ? 0x7f800000ull : 0x7ff0000000000000ull);
    Bits non_finite = 0;
    for (std::size_t i = 0; i < take; ++i) {
      non_finite |= static_cast<Bits>((std::bit_cast<Bits>(from[i]) & kExponent) == kExponent);
    }
    any_non_finite_ = any_non_finite_ || non_finite != 0;
    chunk_first_ += take;
    done += take;
  }
  return done / channels_;
}

std::size_t BinaryReader::read(std::span<double> out) {
  std::size_t got = 0;
  if constexpr (std::endian::native == std::endian::little) {
    got = format_ == SampleFormat::kFloat32 ? read_chunked(floats_, out)
                                            : read_chunked(doubles_, out);
  } else {
    const std::size_t sample_bytes = width_ * channels_;
    const std::size_t max_samples = out.size() / channels_;
    buffer_.resize(max_samples * sample_bytes);
    in_.read(reinterpret_cast<char*>(buffer_.data()), static_cast<std::streamsize>(buffer_.size()));
    got = static_cast<std::size_t>(in_.gcount()) / sample_bytes;
    for (std::size_t i = 0; i < got * channels_; ++i) {
      const unsigned char* bytes = buffer_.data() + i * width_;
      out[i] = format_ == SampleFormat::kFloat32 ? decode_le<float, std::uint32_t>(bytes)
                                                 : decode_le<double, std::uint64_t>(bytes);
    }
  }
  // The search for the culprit only on failure (found while reading on
  // little-endian hosts; checked here for the others).
  bool non_finite = any_non_finite_;
  any_non_finite_ = false;
  if constexpr (std::endian::native != std::endian::little) {
    for (std::size_t i = 0; i < got * channels_; ++i)
      non_finite = non_finite || !std::isfinite(out[i]);
  }
  if (non_finite) {
    for (std::size_t i = 0; i < got * channels_; ++i) {
      if (!std::isfinite(out[i])) {
        // Samples count from 0 (the stream's indices), channels from 1 (as
        // --channels and --column do), and the byte is where to look.
        const std::size_t sample = read_samples_ + i / channels_;
        throw std::runtime_error(
            path_ + ": sample " + std::to_string(sample) + " (from 0), channel " +
            std::to_string(i % channels_ + 1) + " of " + std::to_string(channels_) + " (byte " +
            std::to_string(sample * sample_bytes() + (i % channels_) * width_) + ") is not finite");
      }
    }
  }
  read_samples_ += got;
  return got;
}

std::size_t BinaryReader::read(std::size_t max_samples, std::vector<double>& values) {
  const std::size_t old = values.size();
  values.resize(old + max_samples * channels_);
  const std::size_t got = read(std::span<double>(values).subspan(old));
  values.resize(old + got * channels_);
  return got;
}

}  // namespace driftflow::file_source
