#include "results/run_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "driftflow/result_file.hpp"
#include "driftflow/run_thread.hpp"
#include "results/sha256.hpp"

namespace driftflow::results {
namespace fs = std::filesystem;
namespace {

constexpr std::string_view kStagingPrefix = ".staging-";

std::string make_run_id(std::chrono::system_clock::time_point start) {
  std::string id = utc_iso8601(start);
  id.erase(std::remove_if(id.begin(), id.end(), [](char c) { return c == '-' || c == ':'; }),
           id.end());
  return id + "-" + std::to_string(::getpid());
}

// Each run holds an exclusive flock on OUT/.staging-ID.lock for as long as
// it lives (the kernel drops it when the process dies, however it dies), so
// a staging folder whose lock can be taken belongs to a run that is gone.
int lock_staging(const fs::path& staging, bool wait) {
  const int fd = ::open((staging.string() + ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return -1;
  if (::flock(fd, LOCK_EX | (wait ? 0 : LOCK_NB)) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::string manifest_text(const RunManifest& manifest) {
  // Replaced, not thrown: a path or a message need not be valid UTF-8.
  return to_json(manifest).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

// Every regular file under `root`, as paths relative to it, sorted.
std::vector<std::string> files_under(const fs::path& root) {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file()) files.push_back(entry.path().lexically_relative(root).string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// A JSON object's text with `"run": block` as its first member; the rest
// stays byte for byte. Unchanged when the text is no JSON object (or
// already has a "run" member of its own).
std::string with_run_block(const std::string& text, const nlohmann::json& block) {
  const auto parsed = nlohmann::json::parse(text, nullptr, false);
  if (!parsed.is_object() || parsed.contains("run")) return text;
  const auto open = text.find_first_not_of(" \t\r\n");
  if (open == std::string::npos || text[open] != '{') return text;  // e.g. after a BOM
  const auto next = text.find_first_not_of(" \t\r\n", open + 1);
  const bool empty = next != std::string::npos && text[next] == '}';
  return text.substr(0, open + 1) +
         "\n  \"run\": " + block.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
         (empty ? "\n" : ",") + text.substr(open + 1);
}

void mark_json_results(const fs::path& root, const std::vector<std::string>& files,
                       const RunManifest& manifest) {
  nlohmann::json block = {{"run_id", manifest.id}, {"status", manifest.status}};
  const auto& graph = manifest.provenance.value("graph", nlohmann::json::object());
  if (graph.contains("sha256")) block["graph_sha256"] = graph["sha256"];
  // A graph a program gave as text or built: the hash of what ran.
  if (graph.contains("resolved_text_sha256")) {
    block["graph_text_sha256"] = graph["resolved_text_sha256"];
  }
  if (!manifest.partial.empty()) block["partial"] = manifest.partial;
  if (!manifest.error.empty()) block["error"] = manifest.error;
  for (const auto& name : files) {
    if (fs::path(name).extension() != ".json") continue;
    const auto path = root / name;
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    const std::string original = text.str();
    const std::string marked = with_run_block(original, block);
    if (marked != original) write_file_atomically(path, marked);
  }
}

// The network streams' received counts (network.json, written by the
// engine) beside their bindings in the provenance: which samples this run got.
void add_network_counts(const fs::path& root, RunManifest& manifest) {
  if (!manifest.provenance.contains("network")) return;
  auto& streams = manifest.provenance["network"];
  if (!streams.is_array() || streams.empty()) return;
  std::ifstream in(root / "network.json");
  if (!in) return;
  const auto stats = nlohmann::json::parse(in, nullptr, false);
  if (!stats.is_object() || !stats.contains("network")) return;
  for (const auto& s : stats["network"]) {
    for (auto& binding : streams) {
      if (binding.value("stream", "") != s.value("stream", "") ||
          binding.value("direction", "") != s.value("direction", "")) {
        continue;
      }
      for (const char* key : {"samples", "gaps", "lost_samples", "gap_ranges", "session_breaks"}) {
        if (s.contains(key)) binding[key] = s[key];
      }
      // The endpoint the socket used: a wildcard port (tcp://host:*) is
      // recorded as the port bound, the binding's text beside it.
      const std::string used = s.value("endpoint", "");
      if (!used.empty() && used != binding.value("endpoint", "")) {
        binding["endpoint_configured"] = binding.value("endpoint", "");
        binding["endpoint"] = used;
      }
    }
  }
}

void list_files(const fs::path& root, const std::vector<std::string>& files,
                RunManifest& manifest) {
  for (const auto& name : files) {
    const auto path = root / name;
    manifest.files.push_back(
        {fs::path(name).generic_string(), fs::file_size(path), sha256_of_file(path)});
  }
}

// A staging folder whose run is gone (killed, or its publishing failed)
// holds what that run wrote: set aside as the failed run's files, with a
// run.json that says so, as a run that failed itself would have left them.
void set_aside_abandoned_staging(const fs::path& dir, const std::string& own,
                                 const RunFolder::Log& log) {
  std::error_code ec;
  std::vector<fs::path> abandoned;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(kStagingPrefix, 0) != 0 || name == own || !entry.is_directory(ec)) continue;
    const int fd = lock_staging(entry.path(), false);
    if (fd < 0) continue;  // its run is still going
    ::close(fd);
    abandoned.push_back(entry.path());
  }
  for (const auto& path : abandoned) {
    fs::remove(path.string() + ".lock", ec);
    if (fs::is_empty(path, ec)) {
      fs::remove(path, ec);
      continue;
    }
    const auto aside = dir / kFailedRunFolder;
    std::error_code moved;
    fs::remove_all(aside, moved);
    fs::rename(path, aside, moved);
    if (moved) {
      log("driftflow: cannot set aside " + path.string() + ": " + moved.message());
      continue;
    }
    RunManifest manifest;
    manifest.id = path.filename().string().substr(kStagingPrefix.size());
    manifest.status = "failed";
    manifest.exit_code = -1;
    manifest.error = "the run did not finish (its process is gone): these are the files it had";
    try {
      list_files(aside, files_under(aside), manifest);
      write_file_atomically(aside / kManifestName, manifest_text(manifest));
    } catch (const std::exception& e) {
      log("driftflow: " + aside.string() + ": no run.json: " + e.what());
    }
    log("driftflow: " + path.string() + " was left by a run that did not finish; its files are " +
        "now in " + aside.string());
  }
}

// Renames and removals reach the disk before the manifest says they happened.
void sync_folder(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// Held while a run publishes, so two runs into one folder never interleave
// their renames.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& dir) {
    fd_ = ::open((dir / ".publish.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    // A stop signal while another run holds the lock is no reason to go on
    // without it: the wait goes on.
    while (fd_ >= 0 && ::flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
    }
  }
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

RunFolder::RunFolder(fs::path output_dir, std::string graph_name, Log log)
    : output_dir_(std::move(output_dir)),
      graph_(std::move(graph_name)),
      started_(std::chrono::system_clock::now()),
      log_(std::move(log)) {
  id_ = make_run_id(started_);
  fs::create_directories(output_dir_);
  const std::string own = std::string(kStagingPrefix) + id_;
  staging_ = output_dir_ / own;
  staging_lock_ = lock_staging(staging_, true);
  if (staging_lock_ < 0) {
    throw std::runtime_error("cannot create " + staging_.string() +
                             ".lock: " + std::strerror(errno));
  }
  {
    FolderLock lock(output_dir_);
    set_aside_abandoned_staging(output_dir_, own, log_);
  }
  fs::remove_all(staging_);
  fs::create_directory(staging_);
  // Its entry must survive a crash: a checkpoint may point into it.
  sync_folder(output_dir_);
}

RunFolder::RunFolder(fs::path output_dir, std::string graph_name, Log log, Resume resume)
    : output_dir_(std::move(output_dir)),
      graph_(std::move(graph_name)),
      id_(std::move(resume.run_id)),
      started_(std::chrono::system_clock::now()),
      log_(std::move(log)) {
  const std::string own = std::string(kStagingPrefix) + id_;
  staging_ = output_dir_ / own;
  std::error_code ec;
  if (!fs::is_directory(staging_, ec)) {
    throw std::runtime_error("the checkpoint's run " + id_ + " left no " + staging_.string() +
                             " (its results were published, or a later run set them aside in " +
                             (output_dir_ / kFailedRunFolder).string() +
                             "): nothing to resume into");
  }
  staging_lock_ = lock_staging(staging_, false);
  if (staging_lock_ < 0) {
    throw std::runtime_error(staging_.string() + " is in use by a run that is still going");
  }
  FolderLock lock(output_dir_);
  set_aside_abandoned_staging(output_dir_, own, log_);
}

RunFolder::~RunFolder() {
  std::error_code ec;
  if (!finished_ && !keep_on_failure_) fs::remove_all(staging_, ec);
  // Released last: until then no other run takes the folder for abandoned.
  fs::remove(staging_.string() + ".lock", ec);
  if (staging_lock_ >= 0) ::close(staging_lock_);
}

void RunFolder::finish(const RunResult& result) {
  RunManifest manifest;
  manifest.id = id_;
  manifest.graph = graph_;
  manifest.exit_code = result.exit_code;
  manifest.error = result.error;
  manifest.partial = result.partial;
  manifest.status = result.exit_code == 1     ? "failed"
                    : !result.partial.empty() ? "partial"
                                              : "complete";
  manifest.started_utc = utc_iso8601(started_);
  manifest.ended_utc = utc_iso8601(std::chrono::system_clock::now());
  // From here on the staging folder is never removed unread: what publishing
  // could not move stays there (and a later run reports it as abandoned).
  finished_ = true;
  manifest.provenance = provenance_;
  add_network_counts(staging_, manifest);
  if (manifest.status == "failed" && keep_on_failure_) {
    log_("driftflow: " + staging_.string() +
         " keeps the failed run's output up to its last checkpoint (continue with --resume)");
    return;
  }
  if (manifest.status == "failed") {
    set_aside(manifest);
    return;
  }
  try {
    publish(manifest);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot publish the run's results: " + std::string(e.what()));
  }
}

void RunFolder::publish(RunManifest& manifest) {
  const auto files = files_under(staging_);
  mark_json_results(staging_, files, manifest);
  list_files(staging_, files, manifest);
  // Written before anything in the folder changes: a full disk or an
  // unwritable manifest leaves the previous run published as it was.
  const auto pending = output_dir_ / (".run.json." + id_);
  write_file_atomically(pending, manifest_text(manifest));
  try {
    move_into_place(manifest, files, pending);
  } catch (...) {
    std::error_code ec;
    fs::remove(pending, ec);
    throw;
  }
  std::error_code ec;
  fs::remove_all(staging_, ec);
  log_("driftflow: published " + std::to_string(files.size()) + " result file" +
       (files.size() == 1 ? "" : "s") + " in " + output_dir_.string() + " (run " + manifest.id +
       ", " + manifest.status + "; listed in run.json)");
  if (manifest.status == "partial") {
    log_(
        "driftflow: results published as partial (run.json says why): " + manifest.partial.front() +
        (manifest.partial.size() > 1
             ? " (and " + std::to_string(manifest.partial.size() - 1) + " more)"
             : std::string()));
  }
}

void RunFolder::move_into_place(const RunManifest& manifest, const std::vector<std::string>& files,
                                const fs::path& pending) {
  // Files this run read are never removed, even where the previous run
  // published them (a graph that reads the results of another).
  std::set<fs::path> read;
  for (const auto& input : manifest.provenance.value("inputs", nlohmann::json::array())) {
    read.insert(fs::path(input.value("path", std::string())).lexically_normal());
  }
  FolderLock lock(output_dir_);
  // Signals wait while a run publishes: a second Ctrl-C (which exits at
  // once) must not land between the first rename and run.json.
  const StopSignalsBlocked signals;
  std::optional<RunManifest> previous;
  try {
    previous = read_manifest(output_dir_);
  } catch (const std::exception&) {
    // An unreadable manifest lists nothing that could be removed.
  }
  // From here until the new manifest lands the folder has none: a run cut
  // short in between leaves a folder `report` refuses, never a mix it shows.
  fs::remove(output_dir_ / kManifestName);
  std::set<std::string> published;
  for (const auto& name : files) {
    const auto target = output_dir_ / name;
    if (fs::path(name).has_parent_path()) fs::create_directories(target.parent_path());
    fs::rename(staging_ / name, target);
    published.insert(fs::path(name).generic_string());
  }
  if (previous) {
    for (const auto& old : previous->files) {
      const auto path = output_dir_ / old.path;
      std::error_code ec;
      if (published.count(old.path) || read.count(fs::absolute(path, ec).lexically_normal())) {
        continue;
      }
      fs::remove(path, ec);
    }
  }
  sync_folder(output_dir_);
  fs::rename(pending, output_dir_ / kManifestName);
  sync_folder(output_dir_);
}

void RunFolder::set_aside(RunManifest& manifest) {
  const auto files = files_under(staging_);
  if (files.empty()) {
    fs::remove_all(staging_);
    return;
  }
  const auto aside = output_dir_ / kFailedRunFolder;
  {
    FolderLock lock(output_dir_);
    fs::remove_all(aside);
    fs::rename(staging_, aside);
  }
  log_("driftflow: the failed run's files are in " + aside.string() + " (not published; " +
       output_dir_.string() + " keeps the results it had)");
  // Marked and listed once they are safe: on a full disk these writes fail.
  try {
    mark_json_results(aside, files, manifest);
    list_files(aside, files, manifest);
    write_file_atomically(aside / kManifestName, manifest_text(manifest));
  } catch (const std::exception& e) {
    throw std::runtime_error("the failed run's files are in " + aside.string() +
                             ", but its run.json could not be written: " + e.what());
  }
}

}  // namespace driftflow::results
