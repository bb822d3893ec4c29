#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "driftflow/batch.hpp"

namespace driftflow {
namespace {

// Free batches kept per pool: enough for the few batches in flight on a
// link, few enough that a burst does not pin memory for the rest of a run.
constexpr std::size_t kMaxFree = 16;

class SpinLock {
 public:
  explicit SpinLock(std::atomic_flag& flag) : flag_(flag) {
    while (flag_.test_and_set(std::memory_order_acquire)) {
    }
  }
  ~SpinLock() { flag_.clear(std::memory_order_release); }
  SpinLock(const SpinLock&) = delete;
  SpinLock& operator=(const SpinLock&) = delete;

 private:
  std::atomic_flag& flag_;
};

}  // namespace

void OutputBatch::shrink(std::size_t samples) {
  const std::size_t values = samples * batch_->channels_;
  if (values > batch_->values_.size()) {
    throw std::logic_error("OutputBatch::shrink to " + std::to_string(samples) +
                           " samples, more than the " + std::to_string(batch_->samples()) +
                           " allocated");
  }
  batch_->values_.resize(values);
}

BatchPool::~BatchPool() {
  for (Batch* batch : free_) delete batch;
}

OutputBatch BatchPool::allocate(std::size_t samples, std::uint32_t channels) {
  if (channels == 0) throw std::logic_error("a batch needs at least one channel");
  Batch* batch = nullptr;
  {
    SpinLock lock(lock_);
    if (!free_.empty()) {
      batch = free_.back();
      free_.pop_back();
    }
  }
  if (batch == nullptr) {
    batch = new Batch;
    batch->pool_ = this;
  }
  batch->channels_ = channels;
  batch->sample_rate_hz_ = 0;
  batch->unit_.clear();
  batch->label_.clear();
  batch->first_index_ = 0;
  batch->first_timestamp_ns_ = 0;
  // resize keeps the capacity of a recycled buffer: no allocation in steady state.
  batch->values_.resize(samples * channels);
  return OutputBatch(boost::intrusive_ptr<Batch>(batch));
}

void BatchPool::recycle(Batch* batch) {
  {
    SpinLock lock(lock_);
    if (free_.size() < kMaxFree) {
      free_.push_back(batch);
      return;
    }
  }
  delete batch;
}

OutputBatch BatchPool::shaped_like(const Batch& like) {
  OutputBatch out = allocate(like.samples(), like.channels());
  out.set_sample_rate_hz(like.sample_rate_hz());
  out.set_unit(like.unit());
  out.set_label(like.label());
  out.set_first_index(like.first_index());
  out.set_first_timestamp_ns(like.first_timestamp_ns());
  return out;
}

OutputBatch BatchPool::copy_of(const Batch& like) {
  OutputBatch out = shaped_like(like);
  const auto from = like.values();
  std::copy(from.begin(), from.end(), out.values().begin());
  return out;
}

}  // namespace driftflow
