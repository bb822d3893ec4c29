#pragma once
// What model_identifier holds between messages, and that as checkpoint
// state (docs/checkpoint.md): the identified channel's values from the
// first sample a window still to come needs, the batches held back until
// every sample in them belongs to an identified window, the counters that
// place both in the record, each window's result (identify.json lists
// them), and the notes of windows a stop request abandoned.
//
// Whole-record mode (window 0) holds the record to its end, so a
// checkpoint saves all of it, every time: simple and exact, at the cost of
// writing it again at each checkpoint (saving only what arrived since the
// previous one is a later improvement). The held batches are saved once:
// the channel values they still cover are read back out of them.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <driftflow/batch.hpp>
#include <driftflow/state.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace model_identifier {

// A batch's values and metadata, as a checkpoint keeps it.
struct BatchCopy {
  std::uint32_t channels = 1;
  double sample_rate_hz = 0;
  std::string unit;
  std::string label;
  std::uint64_t first_index = 0;
  std::int64_t first_timestamp_ns = 0;
  std::vector<double> values;

  std::size_t samples() const { return values.size() / channels; }
};

// A batch held back: the one received (shared, never copied), or after a
// restore the copy a checkpoint saved of it, which the node emits as a new
// batch equal to the original (values, metadata, boundaries).
class HeldBatch {
 public:
  explicit HeldBatch(const driftflow::Batch& received) : received_(&received) {}
  explicit HeldBatch(BatchCopy saved) : saved_(std::move(saved)) {}

  const driftflow::Batch* received() const { return received_.get(); }  // null: restored
  const BatchCopy& saved() const { return saved_; }                     // when restored
  std::size_t samples() const { return received_ ? received_->samples() : saved_.samples(); }
  std::uint32_t channels() const { return received_ ? received_->channels() : saved_.channels; }
  std::span<const double> values() const {
    return received_ ? received_->values() : std::span<const double>(saved_.values);
  }
  BatchCopy copy() const;

 private:
  driftflow::BatchPtr received_;
  BatchCopy saved_;
};

// Which windows are identified: `window` samples each (0: the whole record,
// once, at its end), disjoint or starting every `hop` samples.
struct WindowPlan {
  std::size_t window = 0;
  bool sliding = false;
  std::size_t hop = 1;
};

class IdentifierState {
 public:
  IdentifierState(WindowPlan plan, std::uint32_t channel) : plan_(plan), channel_(channel) {}

  // Takes a batch in (held by reference, its channel's values copied).
  void append(const driftflow::Batch& batch);
  // First sample (counted from the stream's first) of the next window not
  // yet identified, once it has arrived whole; never in whole-record mode.
  std::optional<std::size_t> next_window() const;
  // The channel's values of samples begin .. begin + count - 1, which have
  // arrived and not been dropped.
  std::span<const double> values(std::size_t begin, std::size_t count) const;
  // The window starting at `begin` is identified (or abandoned): its
  // samples are released, and those no later window needs dropped.
  void window_done(std::size_t begin);
  // The end of the stream: every sample is released.
  void release_all() { released_ = samples_seen_; }
  // Hands every held batch whose samples are all released to `send`, in
  // order, and lets go of it.
  void pop_released(const std::function<void(const HeldBatch&)>& send);

  void add_result(nlohmann::json result) { results_.push_back(std::move(result)); }
  // Why a window has no result (mark_partial's text); a restore gives
  // them back, for the resumed run to be marked partial too.
  void add_abandoned(std::string why) { abandoned_.push_back(std::move(why)); }

  std::size_t samples_seen() const { return samples_seen_; }
  std::size_t windows_done() const { return windows_done_; }
  std::uint64_t first_index() const { return first_index_; }
  const std::string& unit() const { return unit_; }
  const std::vector<nlohmann::json>& results() const { return results_; }
  const std::vector<std::string>& abandoned() const { return abandoned_; }
  std::size_t held() const { return held_.size(); }

  void save(driftflow::StateWriter& out) const;
  // Into a state constructed with the same plan and channel, before any
  // batch. Throws std::runtime_error when the bytes are not a state save()
  // wrote (short, inconsistent, or followed by more).
  void restore(driftflow::StateReader& in);

 private:
  WindowPlan plan_;
  std::uint32_t channel_;
  std::vector<double> series_;  // channel values of the samples from `dropped_` on
  std::size_t dropped_ = 0;     // may be ahead of samples_seen_: hop > window skips samples
  std::deque<HeldBatch> held_;  // the samples from `forwarded_` on
  std::size_t samples_seen_ = 0, released_ = 0, forwarded_ = 0, windows_done_ = 0;
  std::uint64_t first_index_ = 0;  // of the stream's first batch
  std::string unit_;               // of the stream
  std::vector<nlohmann::json> results_;
  std::vector<std::string> abandoned_;
};

}  // namespace model_identifier
