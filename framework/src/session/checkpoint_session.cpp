#include "session/checkpoint_session.hpp"

#include <fcntl.h>
#include <google/protobuf/text_format.h>
#include <sys/file.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "checkpoint/snapshot_file.hpp"
#include "results/sha256.hpp"

namespace driftflow {
namespace fs = std::filesystem;
namespace {

// What a checkpoint belongs to: the graph as resolved (its parameters,
// --set overrides applied), so a checkpoint of other parameters is refused.
std::string graph_sha256(const ResolvedGraph& graph) {
  std::string text;
  // Where and how often checkpoints are taken is not the graph: a resume
  // may give another folder or interval on the command line.
  graph::Graph config = graph.config;
  config.clear_checkpoint();
  google::protobuf::TextFormat::PrintToString(config, &text);
  return results::sha256_of_text(text);
}

// The run id of what OUT holds as published, "" when nothing is.
std::string published_run(const fs::path& out_dir) {
  std::ifstream in(out_dir / "run.json");
  if (!in) return {};
  const auto manifest = nlohmann::json::parse(in, nullptr, false);
  return manifest.is_object() ? manifest.value("run_id", "") : "";
}

}  // namespace

CheckpointSession::CheckpointSession(const CheckpointRequest& request, const ResolvedGraph& graph,
                                     const fs::path& out_dir) {
  const std::string dir = request.dir.string();
  std::error_code ec;
  fs::create_directories(request.dir, ec);
  if (ec) throw CheckpointRefused("cannot create " + dir + ": " + ec.message());
  // One run per checkpoint folder: a second one would write over its file.
  lock_fd_ = ::open((request.dir / ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0 || ::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    throw CheckpointRefused(dir + " is in use by another run (one checkpoint folder per run)");
  }
  plan_.dir = request.dir;
  plan_.interval = request.every;
  plan_.graph_sha256 = graph_sha256(graph);
  std::optional<checkpoint::Snapshot> existing;
  try {
    existing = checkpoint::read_snapshot(request.dir);
  } catch (const std::exception& e) {
    throw CheckpointRefused(e.what());
  }
  const bool unfinished = existing && !existing->finished;
  if (!request.resume) {
    if (unfinished && existing->id > 0) {
      throw CheckpointRefused(dir + " holds checkpoint " + std::to_string(existing->id) +
                              " of run " + existing->run_id +
                              ", which did not finish: continue it with --resume, or remove " +
                              dir + " to start over");
    }
    return;
  }
  if (!existing || (unfinished && existing->id == 0)) {
    throw CheckpointRefused(
        dir + " holds no committed checkpoint" +
        (existing ? " (run " + existing->run_id + " stopped before its first one)" : "") +
        ", so there is nothing to resume (run without --resume to start from the beginning)");
  }
  if (existing->finished) {
    throw CheckpointRefused("the run of " + dir + " (" + existing->run_id +
                            ") finished and published its results: nothing to resume");
  }
  if (existing->graph_sha256 != plan_.graph_sha256) {
    throw CheckpointRefused(dir + " is a checkpoint of another graph or other parameters " +
                            "(its graph's SHA-256 " + existing->graph_sha256 + ", this one's " +
                            plan_.graph_sha256 + "): it cannot be resumed with this graph");
  }
  resumed_id_ = existing->id;
  resumed_run_ = existing->run_id;
  plan_.run_id = existing->run_id;
  if (published_run(out_dir) == existing->run_id) {
    already_published_ = true;
    return;
  }
  plan_.resume_from = std::move(existing);
}

CheckpointSession::~CheckpointSession() {
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

void CheckpointSession::started(const std::string& run_id) {
  plan_.run_id = run_id;
  checkpoint::Snapshot start;
  start.graph_sha256 = plan_.graph_sha256;
  start.run_id = run_id;
  checkpoint::write_snapshot(plan_.dir, start);
}

void CheckpointSession::published() {
  checkpoint::Snapshot done;
  done.graph_sha256 = plan_.graph_sha256;
  done.run_id = plan_.run_id;
  done.finished = true;
  checkpoint::write_snapshot(plan_.dir, done);
}

}  // namespace driftflow
