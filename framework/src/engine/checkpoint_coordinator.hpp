#pragma once
// Aligned checkpoints of one run (docs/checkpoint.md). Sources ask it when
// to inject the next marker; every node hands it its state when the marker
// has reached it on every input; when the last node's state for a marker
// is in (the sinks have synced their output by then), the checkpoint is
// committed as one file. Called from every worker thread.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "checkpoint/snapshot_file.hpp"
#include "runtime/run_state.hpp"
#include "runtime/stream_checkpoints.hpp"

namespace driftflow {

struct CheckpointPlan {
  std::filesystem::path dir;
  std::chrono::nanoseconds interval{std::chrono::seconds(10)};
  std::string graph_sha256;
  std::string run_id;  // the run folder's: its staging folder holds the sinks' output
  // Set when resuming: every node is restored from it, markers go on from its id.
  std::optional<checkpoint::Snapshot> resume_from;
};

// Its participants are the graph's nodes, then the streams that come from
// the network (their receivers inject markers and their positions are
// saved: engine/network_input.hpp), then the streams sent to it (each
// sender's position, handed over once its receivers have what the marker
// covers: net/sender_checkpoint.cpp).
class CheckpointCoordinator final : public StreamCheckpoints {
 public:
  struct NodeIdentity {
    std::string name;
    std::string plugin;
    std::string version;
  };
  CheckpointCoordinator(const CheckpointPlan& plan, std::vector<NodeIdentity> nodes,
                        RunShared& shared);

  // For a source that injected `last` so far: the marker to inject now, or
  // 0 when none is due. One checkpoint is in flight at a time: the next is
  // triggered an interval after the previous one, once that one has been
  // committed, and every source injects the triggered one. So the markers
  // of one id meet at every join, and a fast source waits at a join for a
  // slow one at most once per interval, never once per batch.
  std::uint64_t due(std::uint64_t last) override;
  std::uint64_t due_now(std::uint64_t last) override;
  // The id the run's markers start after (the resumed checkpoint's).
  std::uint64_t first_id() const { return base_; }
  // Node `node`'s state at marker `id`; commits the checkpoint when it is
  // the last one missing. A commit that fails fails the run.
  void deliver(std::size_t node, std::uint64_t id, std::vector<std::byte> state) override;
  // The node has finished: no later checkpoint can hold its state, so
  // none is triggered after it, and those it has not saved are dropped
  // (one it saved can still be committed).
  void node_done(std::size_t node);
  std::uint64_t committed() const override;
  std::chrono::nanoseconds interval() const override { return interval_; }
  bool closed() const override;

 private:
  void commit(std::uint64_t id, std::vector<std::optional<std::vector<std::byte>>> states);

  // What commits need of the plan (not its resume snapshot, which can be large).
  std::filesystem::path dir_;
  std::chrono::nanoseconds interval_;
  std::string graph_sha256_;
  std::string run_id_;
  std::vector<NodeIdentity> nodes_;
  RunShared& shared_;
  std::uint64_t base_ = 0;
  mutable std::mutex mutex_;
  std::uint64_t triggered_ = 0;
  std::chrono::steady_clock::time_point triggered_at_ = std::chrono::steady_clock::now();
  bool any_done_ = false;  // then nothing more is triggered
  std::map<std::uint64_t, std::vector<std::optional<std::vector<std::byte>>>> pending_;
  std::vector<bool> done_;
  std::uint64_t committed_ = 0;
  bool committing_ = false;  // a complete checkpoint is being written
};

}  // namespace driftflow
