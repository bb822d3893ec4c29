#pragma once
// One consumer of a stream, as the producing node's runner sees it. A
// stream with several consumers has one link each; every link carries
// every message, in order, with the stream's sequence number.
//   DirectLink   the consumer runs on the producer's thread (a fused chain)
//   QueueLink    the consumer has a thread of its own (several inputs)
//   NetworkLink  the stream leaves the process: serialized once, here
#include <cstdint>
#include <memory>
#include <vector>

#include "driftflow/batch.hpp"
#include "driftflow/messages.pb.h"
#include "driftflow/ports.hpp"

namespace driftflow {

using ModelPtr = std::shared_ptr<const msg::ModelUpdate>;

class Link {
 public:
  virtual ~Link() = default;
  // `batch` may be moved from by the last link of a stream (it then holds
  // the only reference, and a consumer may write in place).
  virtual void push_batch(BatchPtr&& batch, std::uint64_t sequence) = 0;
  virtual void push_model(const ModelPtr& model, std::uint64_t sequence) = 0;
  // `samples`: how many the stream carried in all.
  virtual void push_end(std::uint64_t samples, std::uint64_t sequence) = 0;
  // Checkpoint marker `id` (docs/checkpoint.md): everything pushed before
  // it belongs to that checkpoint, everything after to the next. Markers
  // carry no sequence number: they are not part of the stream's data.
  virtual void push_checkpoint(std::uint64_t id) = 0;
};

// Hands one batch to every link of a stream: all but the last share it,
// the last takes `batch`'s reference, so a sole consumer may write in place.
inline void push_to_all(const std::vector<std::unique_ptr<Link>>& links, BatchPtr&& batch,
                        std::uint64_t sequence) {
  for (std::size_t i = 0; i + 1 < links.size(); ++i) {
    BatchPtr shared = batch;
    links[i]->push_batch(std::move(shared), sequence);
  }
  links.back()->push_batch(std::move(batch), sequence);
}

}  // namespace driftflow
