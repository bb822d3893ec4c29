#include "monitor_hub.hpp"

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <driftflow/live_figures.hpp>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "page.hpp"

namespace monitor {
namespace {

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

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
  std::vector<std::vector<double>> spare;  // buffers to reuse
  std::vector<std::uint64_t> skipped;      // per stream: samples the analysis never saw
  bool busy = false;
  std::atomic<bool> stopping{false};
  std::mutex stop_mutex;  // for stop_requested only
  std::condition_variable stop_requested;

  std::mutex analysis_mutex;  // the analysis thread writes, the server's reads
  std::vector<StreamAnalysis> analyses;

  std::thread analyst;
  std::unique_ptr<HttpServer> server;  // last: stopped before the rest goes
  // The server, for its own figures in a snapshot, once its constructor
  // has returned (a snapshot can be asked for before that).
  std::atomic<const HttpServer*> serving{nullptr};

  void analyse();
  void wait_until_analysed(std::chrono::milliseconds within);
  std::string snapshot();
};

std::shared_ptr<MonitorHub> MonitorHub::join(const HubOptions& options) {
  const std::string key = options.server.host + ":" + std::to_string(options.server.port);
  const std::lock_guard lock(hubs_mutex());
  if (auto hub = hubs()[key].lock()) return hub;
  std::shared_ptr<MonitorHub> hub(new MonitorHub(options));
  hub->started_now_ = true;
  hubs()[key] = hub;
  return hub;
}

MonitorHub::MonitorHub(const HubOptions& options) : state_(std::make_unique<State>()) {
  state_->options = options;
  State* s = state_.get();
  s->server = std::make_unique<HttpServer>(
      options.server, [s] { return s->snapshot(); }, kPageHtml);
  s->serving.store(s->server.get());
  s->analyst = std::thread([s] { s->analyse(); });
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
  const std::scoped_lock lock(state_->data_mutex, state_->handoff_mutex, state_->analysis_mutex);
  state_->counts.emplace_back(settings);
  state_->analyses.emplace_back(settings);
  state_->skipped.push_back(0);
  return state_->counts.size() - 1;
}

MonitorHub::StreamId MonitorHub::add_model_stream(const std::string& name) {
  const std::lock_guard lock(state_->data_mutex);
  state_->models.push_back({name, 0, nullptr});
  return state_->models.size() - 1;
}

void MonitorHub::add_batch(StreamId stream, const BatchView& batch, std::int64_t arrival_ns) {
  State& s = *state_;
  {
    const std::lock_guard lock(s.data_mutex);
    s.counts[stream].add(batch, arrival_ns);
  }
  // The analysis gets a copy, so the monitor holds none of the graph's
  // batches; when its thread holds the hand-over or its queue is full, the
  // batch is left out of the analysis (before the copy), never out of the
  // graph, and the graph never waits.
  std::unique_lock handoff(s.handoff_mutex, std::try_to_lock);
  if (!handoff.owns_lock()) {
    // Counted under the data lock instead: the hand-over's is taken.
    const std::lock_guard lock(s.data_mutex);
    s.counts[stream].skip_analysis(batch.samples());
    return;
  }
  if (s.queue.size() >= s.options.analysis_queue) {
    s.skipped[stream] += batch.samples();
    return;
  }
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
  s.queue.push_back(std::move(job));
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
  // analysis_queue batches.
  s.wait_until_analysed(std::chrono::seconds(2));
  std::uint64_t skipped = 0;
  {
    const std::scoped_lock lock(s.data_mutex, s.handoff_mutex);
    s.ended = true;
    for (std::size_t k = 0; k < s.counts.size(); ++k) {
      skipped += s.skipped[k] + s.counts[k].analysis_skipped();
    }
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

void MonitorHub::close_viewers(std::chrono::milliseconds within) { state_->server->finish(within); }

void MonitorHub::State::analyse() {
  lower_to_idle_priority();
  std::deque<Job> jobs;
  for (;;) {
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
      if (queue.empty() && stopping.load()) return;
      jobs.swap(queue);
      busy = !jobs.empty();
    }
    if (jobs.empty()) {
      // Polled rather than signalled, so the graph's threads never pay for
      // waking this one; 20 ms is well inside a refresh.
      std::unique_lock lock(stop_mutex);
      stop_requested.wait_for(lock, std::chrono::milliseconds(20),
                              [this] { return stopping.load(); });
      continue;
    }
    for (const Job& job : jobs) {
      const std::lock_guard lock(analysis_mutex);
      analyses[job.stream].add(job.view());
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

// On the server's thread: copies the figures under the locks (the graph
// waits for the copy of the counts only) and formats them outside.
std::string MonitorHub::State::snapshot() {
  std::vector<StreamCounts> counts_now;
  std::vector<ModelSeen> models_now;
  bool ended_now = false;
  {
    const std::lock_guard lock(data_mutex);
    counts_now = counts;
    models_now = models;
    ended_now = ended;
  }
  std::vector<StreamAnalysis> analyses_now;
  std::vector<std::uint64_t> skipped_now;
  {
    const std::lock_guard lock(handoff_mutex);
    skipped_now = skipped;
  }
  {
    const std::lock_guard lock(analysis_mutex);
    analyses_now = analyses;
  }
  const std::int64_t now = monotonic_ns();
  nlohmann::json j = {{"graph", options.graph},
                      {"elapsed_s", static_cast<double>(now - started_ns) * 1e-9},
                      {"ended", ended_now}};
  j["streams"] = nlohmann::json::array();
  for (std::size_t k = 0; k < counts_now.size() && k < analyses_now.size(); ++k) {
    nlohmann::json figures;
    counts_now[k].describe(figures, now);
    analyses_now[k].describe(figures);
    figures["skipped_samples"] =
        (k < skipped_now.size() ? skipped_now[k] : 0) + counts_now[k].analysis_skipped();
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
  return j.dump();
}

}  // namespace monitor
