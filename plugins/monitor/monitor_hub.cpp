#include "monitor_hub.hpp"

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <driftflow/live_figures.hpp>
#include <driftflow/run_thread.hpp>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "page.hpp"

namespace monitor {
namespace {

// The analysis thread runs at idle priority: it takes CPU time no other
// thread of the machine wants, so it never competes with the graph.
void lower_to_idle_priority() {
  sched_param none{};
  none.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_IDLE, &none);  // best effort: figures lag, not data
}

// A copy of a batch's values, for the analysis thread.
struct Job {
  std::size_t stream = 0;
  std::uint64_t first_index = 0;
  double rate_hz = 0;
  std::uint32_t channels = 1;
  std::vector<double> values;
  BatchView view() const {
    BatchView v;
    v.first_index = first_index;
    v.sample_rate_hz = rate_hz;
    v.channels = channels;
    v.values = values;
    return v;
  }
};

struct ModelSeen {
  std::string name;
  std::uint64_t updates = 0;
  nlohmann::json latest;
};

std::mutex& hubs_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, std::weak_ptr<MonitorHub>>& hubs() {
  static std::map<std::string, std::weak_ptr<MonitorHub>> h;
  return h;
}

}  // namespace

// One stream's statistics, with the lock the analysis thread and the
// server's take to reach them (each stream its own, so adding a stream
// never waits for the analysis of another).
struct AnalysisSlot {
  std::mutex mutex;
  std::optional<StreamAnalysis> analysis;  // set before the stream's id is handed out
};

constexpr std::size_t kMaxStreams = 1024;
constexpr std::size_t kJobCost = 16;  // in values: what a queued batch costs besides its values

struct MonitorHub::State {
  HubOptions options;
  std::int64_t started_ns = monotonic_ns();
  driftflow::live::Watch watch;  // nodes publish their figures while this exists

  // Counts: written by the graph's threads, read by the server's.
  std::mutex data_mutex;
  std::vector<StreamCounts> counts;
  std::vector<ModelSeen> models;
  int members = 0, finished = 0;
  bool ended = false;

  // The hand-over to the analysis thread: the graph's threads only try_lock it.
  std::mutex handoff_mutex;
  std::deque<Job> queue;
  std::size_t queued_values = 0;           // in `queue`
  std::vector<std::vector<double>> spare;  // buffers to reuse
  bool busy = false;
  std::atomic<bool> stopping{false};
  std::atomic<bool> hurry{false};  // the last node waits for the queue: look now
  std::mutex stop_mutex;           // for stop_requested only
  std::condition_variable stop_requested;

  std::unique_ptr<AnalysisSlot[]> slots{new AnalysisSlot[kMaxStreams]};

  // The last snapshot, reused for 50 ms: however many viewers ask, the
  // counts are copied (under the lock the graph takes) at most 20 times a
  // second. The server's thread only.
  std::string last_snapshot;
  std::int64_t last_snapshot_ns = 0;
  std::atomic<bool> fresh_wanted{false};  // set by close_viewers: the final figures
  // Per stream, its statistics as last described: shown again when the
  // analysis thread (idle priority, perhaps preempted) holds its lock.
  std::vector<nlohmann::json> last_analysis;

  std::thread analyst;
  std::unique_ptr<HttpServer> server;  // last: stopped before the rest goes
  // The server, for its own figures in a snapshot, once its constructor
  // has returned (a snapshot can be asked for before that).
  std::atomic<const HttpServer*> serving{nullptr};

  void analyse();
  void wait_until_analysed(std::chrono::milliseconds within);
  std::string snapshot();
  std::string fresh_snapshot();
};

MonitorHub::Joined MonitorHub::join(const HubOptions& options) {
  static std::uint64_t unshared = 0;
  const std::lock_guard lock(hubs_mutex());
  // Port 0 is "any free port": two nodes asking for it share a page only
  // when they name the same page.
  std::string key =
      options.server.host + ":" + std::to_string(options.server.port) + "|" + options.page;
  if (options.server.port == 0 && options.page.empty()) key += "|" + std::to_string(++unshared);
  if (auto hub = hubs()[key].lock()) return {hub, false};
  std::shared_ptr<MonitorHub> hub(new MonitorHub(options));
  hubs()[key] = hub;
  std::erase_if(hubs(), [](const auto& entry) { return entry.second.expired(); });
  return {hub, true};
}

MonitorHub::MonitorHub(const HubOptions& options) : state_(std::make_unique<State>()) {
  state_->options = options;
  State* s = state_.get();
  s->server = std::make_unique<HttpServer>(
      options.server, [s] { return s->snapshot(); }, kPageHtml);
  s->serving.store(s->server.get());
  // From the node's constructor, on the thread that builds the nodes: the
  // thread is started with the stop signals blocked (run_thread.hpp).
  s->analyst = driftflow::start_run_thread([s] { s->analyse(); });
}

MonitorHub::~MonitorHub() {
  state_->server.reset();  // first: it reads what the rest holds
  {
    const std::lock_guard lock(state_->stop_mutex);
    state_->stopping = true;
  }
  state_->stop_requested.notify_one();
  state_->analyst.join();
}

const HttpServer& MonitorHub::server() const { return *state_->server; }

MonitorHub::StreamId MonitorHub::add_stream(const std::string& name, bool network) {
  StreamSettings settings = state_->options.stream_defaults;
  settings.name = name;
  settings.network = network;
  const std::lock_guard lock(state_->data_mutex);
  const StreamId id = state_->counts.size();
  if (id >= kMaxStreams) {
    throw std::runtime_error("a monitor page shows at most " + std::to_string(kMaxStreams) +
                             " streams");
  }
  {
    AnalysisSlot& slot = state_->slots[id];
    const std::lock_guard slot_lock(slot.mutex);  // free: no job names this stream yet
    slot.analysis.emplace(settings);
  }
  state_->counts.emplace_back(settings);
  return id;
}

MonitorHub::StreamId MonitorHub::add_model_stream(const std::string& name) {
  const std::lock_guard lock(state_->data_mutex);
  state_->models.push_back({name, 0, nullptr});
  return state_->models.size() - 1;
}

void MonitorHub::add_batch(StreamId stream, const BatchView& batch, std::int64_t arrival_ns) {
  State& s = *state_;
  // The analysis gets a copy, so the monitor holds none of the graph's
  // batches. When its thread holds the hand-over, or the queue is full,
  // the batch is left out of the analysis (before the copy), never out of
  // the counts, and the graph never waits for that thread.
  bool queued = false;
  {
    std::unique_lock handoff(s.handoff_mutex, std::try_to_lock);
    // A job costs its values and a fixed part (its record and buffer), so
    // the bound holds for small batches too.
    const std::size_t cost = batch.values.size() + kJobCost;
    if (!batch.values.empty() && handoff.owns_lock() &&
        (s.queue.empty() || s.queued_values + cost <= s.options.analysis_queue)) {
      Job job;
      if (!s.spare.empty()) {
        job.values = std::move(s.spare.back());
        s.spare.pop_back();
      }
      job.stream = stream;
      job.first_index = batch.first_index;
      job.rate_hz = batch.sample_rate_hz;
      job.channels = batch.channels;
      job.values.assign(batch.values.begin(), batch.values.end());
      s.queued_values += cost;
      s.queue.push_back(std::move(job));
      queued = true;
    }
  }
  const std::lock_guard lock(s.data_mutex);
  s.counts[stream].add(batch, arrival_ns);
  if (!queued) s.counts[stream].skip_analysis(batch.samples());
}

void MonitorHub::add_model(StreamId stream, nlohmann::json model) {
  const std::lock_guard lock(state_->data_mutex);
  ModelSeen& seen = state_->models[stream];
  ++seen.updates;
  seen.latest = std::move(model);
}

void MonitorHub::end_stream(StreamId stream) {
  const std::lock_guard lock(state_->data_mutex);
  state_->counts[stream].end();
}

void MonitorHub::member_joined() {
  const std::lock_guard lock(state_->data_mutex);
  ++state_->members;
}

MonitorHub::Finished MonitorHub::member_finished() {
  State& s = *state_;
  {
    const std::lock_guard lock(s.data_mutex);
    if (++s.finished < s.members) return {};
  }
  // What is queued is analysed before the final figures go out: at most
  // analysis_queue values.
  {
    const std::lock_guard lock(s.stop_mutex);
    s.hurry = true;
  }
  s.stop_requested.notify_one();
  s.wait_until_analysed(std::chrono::seconds(2));
  std::uint64_t skipped = 0;
  {
    const std::lock_guard lock(s.data_mutex);
    s.ended = true;
    for (const auto& c : s.counts) skipped += c.analysis_skipped();
  }
  Finished done;
  done.last = true;
  const auto stats = s.server->stats();
  done.summary = "served " + std::to_string(stats.clients_total) +
                 " viewer(s): " + std::to_string(stats.frames_sent) + " updates sent, " +
                 std::to_string(stats.frames_dropped) + " dropped for slow viewers" +
                 (skipped > 0 ? "; " + std::to_string(skipped) +
                                    " samples counted but left out of the plots and statistics "
                                    "(the graph ran ahead of the monitor)"
                              : "");
  return done;
}

void MonitorHub::close_viewers(std::chrono::milliseconds within) {
  state_->fresh_wanted = true;  // the final figures, not a cached snapshot
  state_->server->finish(within);
}

void MonitorHub::State::analyse() {
  lower_to_idle_priority();
  std::deque<Job> jobs;
  while (!stopping.load()) {  // what is still queued at the end is dropped
    {
      // try_lock here too: were this thread to wait on the hand-over, the
      // graph's thread would pay for waking it at every batch.
      std::unique_lock lock(handoff_mutex, std::try_to_lock);
      if (!lock.owns_lock()) {
        std::this_thread::yield();
        continue;
      }
      for (Job& done : jobs) spare.push_back(std::move(done.values));
      jobs.clear();
      jobs.swap(queue);
      queued_values = 0;
      busy = !jobs.empty();
    }
    if (jobs.empty()) {
      // Polled rather than signalled, so the graph's threads never pay for
      // waking this one; 20 ms is well inside a refresh.
      std::unique_lock lock(stop_mutex);
      stop_requested.wait_for(lock, std::chrono::milliseconds(20),
                              [this] { return stopping.load() || hurry.exchange(false); });
      continue;
    }
    for (const Job& job : jobs) {
      AnalysisSlot& slot = slots[job.stream];
      const std::lock_guard lock(slot.mutex);
      slot.analysis->add(job.view());
    }
  }
}

void MonitorHub::State::wait_until_analysed(std::chrono::milliseconds within) {
  const auto until = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < until) {
    {
      const std::lock_guard lock(handoff_mutex);
      if (queue.empty() && !busy) return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

std::string MonitorHub::State::snapshot() {
  const std::int64_t now = monotonic_ns();
  if (fresh_wanted.exchange(false) || last_snapshot_ns == 0 ||
      now - last_snapshot_ns >= 50'000'000) {
    last_snapshot = fresh_snapshot();
    last_snapshot_ns = now;
  }
  return last_snapshot;
}

// On the server's thread: copies the counts under the lock the graph
// takes (the graph waits for that copy only), each stream's statistics
// under its own lock, and formats them outside both.
std::string MonitorHub::State::fresh_snapshot() {
  std::vector<StreamCounts> counts_now;
  std::vector<ModelSeen> models_now;
  bool ended_now = false;
  {
    const std::lock_guard lock(data_mutex);
    counts_now = counts;
    models_now = models;
    ended_now = ended;
  }
  const std::int64_t now = monotonic_ns();
  nlohmann::json j = {{"graph", options.graph},
                      {"elapsed_s", static_cast<double>(now - started_ns) * 1e-9},
                      {"ended", ended_now}};
  j["streams"] = nlohmann::json::array();
  for (std::size_t k = 0; k < counts_now.size(); ++k) {
    nlohmann::json figures;
    counts_now[k].describe(figures, now);
    if (last_analysis.size() <= k) last_analysis.resize(k + 1);
    {
      AnalysisSlot& slot = slots[k];
      // try_lock: the analysis thread runs at idle priority and may be
      // preempted holding it; the page then shows its last figures.
      const std::unique_lock lock(slot.mutex, std::try_to_lock);
      if (lock.owns_lock()) {
        last_analysis[k] = nlohmann::json::object();
        slot.analysis->describe(last_analysis[k]);
      }
    }
    if (last_analysis[k].is_object()) figures.update(last_analysis[k]);
    figures["skipped_samples"] = counts_now[k].analysis_skipped();
    j["streams"].push_back(std::move(figures));
  }
  j["models"] = nlohmann::json::array();
  for (const auto& m : models_now) {
    j["models"].push_back({{"stream", m.name}, {"updates", m.updates}, {"latest", m.latest}});
  }
  j["nodes"] = nlohmann::json::object();
  for (const auto& [node, text] : watch.figures()) {
    auto figures = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (!figures.is_discarded()) j["nodes"][node] = std::move(figures);
  }
  const HttpServer* running = serving.load();
  const auto stats = running ? running->stats() : HttpServer::Stats{};
  j["server"] = {{"clients", stats.clients},
                 {"frames_sent", stats.frames_sent},
                 {"frames_dropped", stats.frames_dropped}};
  // Names and units come from graph files and senders: text that is not
  // UTF-8 is shown with replacement characters rather than refused.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace monitor
