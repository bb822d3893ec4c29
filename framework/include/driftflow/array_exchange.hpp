#pragma once
// Samples handed between a program that embeds driftflow (the Python
// module) and the array_source / array_sink nodes of a graph it runs, by a
// key the program puts in the node's `key` parameter: it offers an array
// under the key before the run, and collects what a sink gathered under
// the sink's key after it. A sink may also call a function per batch (a
// live plot). Thread-safe; one table per process, in libdriftflow, so the
// program and every plugin library see the same one.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "driftflow/batch.hpp"

namespace driftflow::arrays {

// Samples x channels values, row-major (a sample's channels side by side),
// kept alive by `owner` while a source reads them: the program's array is
// read in place, not copied.
struct SourceArray {
  std::shared_ptr<const void> owner;
  const double* values = nullptr;
  std::size_t samples = 0;
  std::uint32_t channels = 1;
};
void offer(const std::string& key, SourceArray array);
// The array offered under `key`, taken out of the table; empty when none is.
std::optional<SourceArray> take(const std::string& key);

struct CollectedStream {
  std::vector<double> values;        // samples x channels, row-major
  std::vector<std::uint64_t> index;  // per sample
  std::vector<double> time_s;        // per sample: first timestamp + i / rate
  std::uint32_t channels = 1;
  double sample_rate_hz = 0;
  std::string unit;
  std::string label;
};
void deposit(const std::string& key, CollectedStream stream);
std::optional<CollectedStream> collect(const std::string& key);

// Called by an array_sink for every batch it receives, on the graph's
// thread; an exception it throws stops the graph like the node's own.
using BatchCallback = std::function<void(const Batch& batch)>;
void set_callback(const std::string& key, BatchCallback callback);
void remove_callback(const std::string& key);
BatchCallback callback(const std::string& key);  // empty when none is set

}  // namespace driftflow::arrays
