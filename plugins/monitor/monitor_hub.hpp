#pragma once
// What every monitor node of one address shares: the web server, the
// analysis thread and the figures of every stream the nodes watch. A
// monitor node joins the hub of its address (the first one starts it, the
// last one to go stops it), so `--monitor` can put one single-input node
// on each stream, which the engine runs on the stream's own thread with
// no hand-over, and still show all of them on one page.
//
// Threads: the nodes call add_batch and friends from the graph's threads
// (never waiting long: counts under a short lock, the copy for analysis
// only through a try_lock); the analysis thread runs at idle priority;
// the server's thread takes snapshots.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "http_server.hpp"
#include "stream_figures.hpp"

namespace monitor {

struct HubOptions {
  ServerOptions server;
  // Nodes with the same address and page share one page. With port 0
  // ("any free port") and no page, a node gets a page of its own.
  std::string page;
  std::string graph;                     // shown on the page
  StreamSettings stream_defaults;        // window, plot points, saturation
  std::size_t analysis_queue = 1 << 16;  // values (samples x channels) waiting for analysis
};

class MonitorHub {
 public:
  // The hub serving `options.server`'s address and `options.page`,
  // started when none is yet (`started` then true: its node prints the
  // address). Throws std::runtime_error when it cannot listen.
  struct Joined {
    std::shared_ptr<MonitorHub> hub;
    bool started = false;
  };
  static Joined join(const HubOptions& options);
  ~MonitorHub();
  MonitorHub(const MonitorHub&) = delete;
  MonitorHub& operator=(const MonitorHub&) = delete;

  const HttpServer& server() const;

  using StreamId = std::size_t;
  // At most 1024 streams per page (std::runtime_error beyond).
  StreamId add_stream(const std::string& name, bool network);
  StreamId add_model_stream(const std::string& name);
  void add_batch(StreamId stream, const BatchView& batch, std::int64_t arrival_ns);
  void add_model(StreamId stream, nlohmann::json model);
  void end_stream(StreamId stream);

  // A member node has seen the end of all its inputs. When the last one
  // has, the queued batches are analysed and the figures marked final;
  // the result says so (and what was served, for the log).
  struct Finished {
    bool last = false;
    std::string summary;
  };
  void member_joined();
  Finished member_finished();
  // Every viewer gets the final figures, then its WebSocket is closed
  // (waiting at most `within` for slow ones).
  void close_viewers(std::chrono::milliseconds within);

 private:
  explicit MonitorHub(const HubOptions& options);
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace monitor
