#pragma once
// The unit of samples that flows between nodes inside a process: an
// immutable, reference-counted batch handed to every consumer of a stream
// without a copy. Nodes read it as a span of doubles; they write new
// samples into an OutputBatch the engine provides (Context::allocate,
// Context::modify), reused from a pool so a steady stream allocates nothing.
// Only where a stream leaves the process is a batch serialized (once, as
// msg::Batch of messages.proto).
#include <atomic>
#include <boost/smart_ptr/intrusive_ptr.hpp>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace driftflow {

class BatchPool;

// Multi-channel samples are interleaved: values()[i * channels() + c] is
// channel c of sample first_index() + i. Channels, rate and unit are the
// same in every batch of a stream (the engine checks it).
class Batch {
 public:
  std::uint32_t channels() const { return channels_; }
  double sample_rate_hz() const { return sample_rate_hz_; }  // 0 when unknown
  const std::string& unit() const { return unit_; }          // e.g. "m/s^2"
  const std::string& label() const { return label_; }        // e.g. "raw"; may be empty
  std::uint64_t first_index() const { return first_index_; }
  std::int64_t first_timestamp_ns() const { return first_timestamp_ns_; }
  std::size_t samples() const { return values_.size() / channels_; }
  std::span<const double> values() const { return values_; }
  // References held right now (the engine writes in place only when it
  // holds the only one).
  std::uint32_t use_count() const { return references_.load(std::memory_order_acquire); }

 private:
  friend class OutputBatch;
  friend class BatchPool;
  friend void intrusive_ptr_add_ref(const Batch* batch);
  friend void intrusive_ptr_release(const Batch* batch);

  std::uint32_t channels_ = 1;
  double sample_rate_hz_ = 0;
  std::string unit_;
  std::string label_;
  std::uint64_t first_index_ = 0;
  std::int64_t first_timestamp_ns_ = 0;
  std::vector<double> values_;
  mutable std::atomic<std::uint32_t> references_{0};
  BatchPool* pool_ = nullptr;  // where the batch goes when the last reference drops
};

// The last reference returns the batch (and its value buffer) to its pool.
void intrusive_ptr_add_ref(const Batch* batch);
void intrusive_ptr_release(const Batch* batch);

using BatchPtr = boost::intrusive_ptr<const Batch>;

// A batch being written by the node that will emit it. Move-only; emitted
// with Context::emit, after which it is immutable.
class OutputBatch {
 public:
  OutputBatch() = default;
  OutputBatch(OutputBatch&&) noexcept = default;
  OutputBatch& operator=(OutputBatch&&) noexcept = default;
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;

  std::span<double> values() { return batch_->values_; }
  std::span<const double> values() const { return batch_->values_; }
  std::uint32_t channels() const { return batch_->channels_; }
  std::uint64_t first_index() const { return batch_->first_index_; }
  std::size_t samples() const { return batch_->samples(); }
  // Fewer samples than allocated (a filter that emits part of a batch).
  void shrink(std::size_t samples);
  void set_first_index(std::uint64_t index) { batch_->first_index_ = index; }
  void set_first_timestamp_ns(std::int64_t ns) { batch_->first_timestamp_ns_ = ns; }
  void set_sample_rate_hz(double rate) { batch_->sample_rate_hz_ = rate; }
  void set_unit(std::string unit) { batch_->unit_ = std::move(unit); }
  void set_label(std::string label) { batch_->label_ = std::move(label); }
  const Batch& view() const { return *batch_; }

  // For the engine: the batch as the consumers will see it, and a batch
  // whose only reference the caller holds, made writable again.
  BatchPtr release() { return BatchPtr(batch_.detach(), false); }
  static OutputBatch reuse(BatchPtr&& sole) {
    return OutputBatch(boost::intrusive_ptr<Batch>(const_cast<Batch*>(sole.detach()), false));
  }
  explicit OutputBatch(boost::intrusive_ptr<Batch> batch) : batch_(std::move(batch)) {}
  explicit operator bool() const { return static_cast<bool>(batch_); }

 private:
  boost::intrusive_ptr<Batch> batch_;
};

// Buffers for one output: batches come back here when their last consumer
// lets go, so a steady stream reuses a few buffers. Thread-safe (consumers
// on other threads release); owned by the engine, outlives every batch.
class BatchPool {
 public:
  BatchPool() = default;
  BatchPool(const BatchPool&) = delete;
  BatchPool& operator=(const BatchPool&) = delete;
  ~BatchPool();

  // A batch of `samples` x `channels` values (not initialized).
  OutputBatch allocate(std::size_t samples, std::uint32_t channels);
  void recycle(Batch* batch);
  // A fresh batch with the metadata and values of `like` (a copy).
  OutputBatch copy_of(const Batch& like);
  // A batch shaped like `like` (metadata, first index, sample count),
  // values not initialized.
  OutputBatch shaped_like(const Batch& like);

 private:
  std::atomic_flag lock_ = ATOMIC_FLAG_INIT;
  std::vector<Batch*> free_;
};

inline void intrusive_ptr_add_ref(const Batch* batch) {
  batch->references_.fetch_add(1, std::memory_order_relaxed);
}

inline void intrusive_ptr_release(const Batch* batch) {
  if (batch->references_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
    auto* mutable_batch = const_cast<Batch*>(batch);
    if (batch->pool_ != nullptr) {
      batch->pool_->recycle(mutable_batch);
    } else {
      delete mutable_batch;
    }
  }
}

}  // namespace driftflow
