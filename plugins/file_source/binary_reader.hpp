#pragma once
// Reader of raw little-endian float32/float64 samples, interleaved by
// channel. The file size must be a whole number of samples: a torn last
// sample means a truncated file, which is an error, not something to hide.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <span>
#include <string>
#include <vector>

namespace driftflow::file_source {

enum class SampleFormat { kFloat32, kFloat64 };

class BinaryReader {
 public:
  // Throws std::runtime_error naming the file on open failure or bad size.
  BinaryReader(const std::string& path, SampleFormat format, std::size_t channels);

  // Fills `out` with up to out.size() / channels samples (channels values
  // each) and returns how many; 0 at the end. Throws on a non-finite
  // value, naming the sample index.
  std::size_t read(std::span<double> out);
  // The same, appended to `values`.
  std::size_t read(std::size_t max_samples, std::vector<double>& values);
  std::uint64_t total_samples() const { return total_samples_; }
  std::size_t sample_bytes() const { return width_ * channels_; }
  // Goes on from sample `sample` (for checkpoints); throws
  // std::runtime_error naming the file when it cannot.
  void seek(std::uint64_t sample);

 private:
  std::ifstream in_;
  std::string path_;
  SampleFormat format_;
  std::size_t channels_;
  std::size_t width_;
  std::uint64_t total_samples_ = 0;
  std::uint64_t read_samples_ = 0;
  // Little-endian hosts read the file in chunks of kChunkBytes (one system
  // call serves many batches) into the format's own type; `chunk_first_` is
  // the next value not yet handed out.
  template <class Float>
  std::size_t read_chunked(std::vector<Float>& chunk, std::span<double> out);
  std::vector<float> floats_;
  std::vector<double> doubles_;
  std::size_t chunk_first_ = 0;
  bool any_non_finite_ = false;        // in what read_chunked handed out last
  std::vector<unsigned char> buffer_;  // big-endian hosts only
};

}  // namespace driftflow::file_source
