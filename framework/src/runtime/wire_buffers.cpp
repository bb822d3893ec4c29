#include "runtime/wire_buffers.hpp"

#include <sys/mman.h>

#include <cstdlib>
#include <new>

namespace driftflow {
namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kSlabBytes = std::size_t{8} << 20;

// Each block starts with its size, so release() knows its list.
constexpr std::size_t kHeader = 64;  // keeps the payload cache-line aligned
constexpr std::size_t kPage = 4096;

std::size_t block_size(std::size_t payload) {
  return (payload + kHeader + kPage - 1) / kPage * kPage;
}

}  // namespace

WireBuffers::~WireBuffers() {
  for (auto& [slab, bytes] : slabs_) std::free(slab);
}

void WireBuffers::destroy(WireBuffers* pool) { pool->unref(); }

void WireBuffers::unref() {
  if (refs_.fetch_sub(1, std::memory_order_acq_rel) == 1) delete this;
}

std::size_t WireBuffers::slab_bytes() const {
  std::lock_guard lock(mutex_);
  std::size_t total = 0;
  for (const auto& slab : slabs_) total += slab.second;
  return total;
}

std::byte* WireBuffers::take(std::size_t block_bytes) {
  std::lock_guard lock(mutex_);
  auto& list = free_[block_bytes];
  if (!list.empty()) {
    std::byte* block = list.back();
    list.pop_back();
    return block;
  }
  if (bump_left_ < block_bytes) {
    // The rest of the old slab is left unused: rare, since a stream's
    // batches are mostly of one size.
    const std::size_t bytes =
        std::max(kSlabBytes, (block_bytes + kHugePage - 1) / kHugePage * kHugePage);
    void* slab = std::aligned_alloc(kHugePage, bytes);
    if (slab == nullptr) throw std::bad_alloc();
    madvise(slab, bytes, MADV_HUGEPAGE);  // a hint: without huge pages it still works
    slabs_.emplace_back(static_cast<std::byte*>(slab), bytes);
    bump_ = static_cast<std::byte*>(slab);
    bump_left_ = bytes;
  }
  std::byte* block = bump_;
  bump_ += block_bytes;
  bump_left_ -= block_bytes;
  return block;
}

zmq::message_t WireBuffers::message(std::size_t size) {
  if (size < kMinPooled) return zmq::message_t(size);
  const std::size_t bytes = block_size(size);
  std::byte* block = take(bytes);
  *reinterpret_cast<std::size_t*>(block) = bytes;
  refs_.fetch_add(1, std::memory_order_relaxed);
  return zmq::message_t(block + kHeader, size, &WireBuffers::release, this);
}

void WireBuffers::release(void* data, void* hint) {
  auto* pool = static_cast<WireBuffers*>(hint);
  std::byte* block = static_cast<std::byte*>(data) - kHeader;
  const std::size_t bytes = *reinterpret_cast<const std::size_t*>(block);
  {
    std::lock_guard lock(pool->mutex_);
    pool->free_[bytes].push_back(block);
  }
  pool->unref();
}

}  // namespace driftflow
