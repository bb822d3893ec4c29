#pragma once
// One run's output folder, published as a whole. The run's sinks write into
// a staging folder inside it (same file system, so publishing is renames);
// at the end:
//   - a run that ended (exit 0, or drained after a signal) is published:
//     its files replace those of the previous run, the previous run's files
//     it did not rewrite are removed, and run.json is written last;
//   - a failed run's files are set aside in failed-run/ with a run.json of
//     their own, and the folder keeps the previous run's results unchanged.
// Every JSON result gets a "run" block (id, status, and what made it
// partial) before it is published, so a result read alone says whether it
// covers the whole input.
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>

#include "results/run_manifest.hpp"
#include "runtime/run_state.hpp"

namespace driftflow::results {

class RunFolder {
 public:
  using Log = std::function<void(const std::string&)>;
  // Creates `output_dir` and the staging folder; a staging folder that a
  // run which is gone left behind is set aside as failed-run/. Throws
  // std::runtime_error when either folder cannot be made.
  RunFolder(std::filesystem::path output_dir, std::string graph_name, Log log);
  // Resuming a checkpointed run (docs/checkpoint.md): takes over the staging
  // folder that run `run_id` left when it was killed, with the sinks'
  // output up to its last checkpoint, and publishes under that run's id.
  // Throws std::runtime_error when that folder is gone or still in use.
  struct Resume {
    std::string run_id;
  };
  RunFolder(std::filesystem::path output_dir, std::string graph_name, Log log, Resume resume);
  // Removes the staging folder unless finish() was called.
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  const std::filesystem::path& staging() const { return staging_; }
  const std::string& run_id() const { return id_; }
  // Written into run.json beside the files (cli/run_provenance.hpp).
  void set_provenance(nlohmann::json provenance) { provenance_ = std::move(provenance); }

  // A checkpointed run: when it fails, its staging folder stays where it is
  // (with the output its last checkpoint covers) for `run --resume`,
  // instead of being set aside; a later run that does not resume sets it
  // aside then.
  void keep_staging_on_failure() { keep_on_failure_ = true; }
  // Publishes nothing and keeps the staging folder as it is, for --resume.
  void keep_for_resume() {
    keep_on_failure_ = true;
    finished_ = true;
  }

  // Publishes the run or sets it aside, by `result` (see above). Throws
  // std::runtime_error when the files cannot be moved or the manifest
  // cannot be written; the folder then has no run.json, which `report` refuses.
  void finish(const RunResult& result);

 private:
  void publish(RunManifest& manifest);
  // The renames and removals of publishing, run.json (written to `pending`) last.
  void move_into_place(const RunManifest& manifest, const std::vector<std::string>& files,
                       const std::filesystem::path& pending);
  void set_aside(RunManifest& manifest);

  std::filesystem::path output_dir_;
  std::filesystem::path staging_;
  std::string graph_;
  std::string id_;
  std::chrono::system_clock::time_point started_;
  Log log_;
  nlohmann::json provenance_ = nlohmann::json::object();
  int staging_lock_ = -1;  // flock held on <staging>.lock while this run lives
  bool finished_ = false;
  bool keep_on_failure_ = false;
};

}  // namespace driftflow::results
