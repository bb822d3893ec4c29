#include "driftflow/batch_state.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace driftflow {

void save_batch(StateWriter& out, const Batch& batch) {
  out.value(batch.channels());
  out.value(batch.sample_rate_hz());
  out.text(batch.unit());
  out.text(batch.label());
  out.value(batch.first_index());
  out.value(batch.first_timestamp_ns());
  out.values(batch.values());
}

BatchPtr restore_batch(StateReader& in, BatchPool& pool) {
  const auto channels = in.value<std::uint32_t>();
  const auto rate = in.value<double>();
  std::string unit = in.text();
  std::string label = in.text();
  const auto first_index = in.value<std::uint64_t>();
  const auto first_timestamp_ns = in.value<std::int64_t>();
  const std::vector<double> values = in.values<double>();
  if (channels == 0 || values.size() % channels != 0) {
    throw std::runtime_error("saved batch: " + std::to_string(values.size()) +
                             " values are not whole samples of " + std::to_string(channels) +
                             " channels");
  }
  OutputBatch batch = pool.allocate(values.size() / channels, channels);
  batch.set_sample_rate_hz(rate);
  batch.set_unit(std::move(unit));
  batch.set_label(std::move(label));
  batch.set_first_index(first_index);
  batch.set_first_timestamp_ns(first_timestamp_ns);
  std::copy(values.begin(), values.end(), batch.values().begin());
  return batch.release();
}

}  // namespace driftflow
