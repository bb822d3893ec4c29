#pragma once
// The per-node half of the engine: the Context a node talks to, its input
// and output links, and the loop its thread runs.
#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "engine/engine.hpp"
#include "runtime/run_state.hpp"

namespace driftflow {

class NodeRunner final : public Context {
 public:
  NodeRunner(const ResolvedNode& node, NodeInstance instance, RunShared& shared);
  ~NodeRunner() override;

  void add_input(const std::string& port, const std::string& stream, MessageKind kind,
                 zmq::socket_t socket);
  void declare_output(const std::string& port, const std::string& stream);
  void add_output_link(const std::string& port, const std::string& stream, zmq::socket_t socket);

  // The node thread's body; never throws (errors go to RunShared::fail).
  void run();

  // Context
  void emit(const std::string& port, const msg::Batch& batch) override;
  void emit(const std::string& port, const msg::ModelUpdate& model) override;
  bool connected(const std::string& port) const override;
  const std::filesystem::path& output_dir() override;
  bool stop_requested() const override;
  void log(const std::string& line) override;
  const std::string& node_name() const override { return name_; }

 private:
  struct Input {
    std::string port;
    std::string stream;
    MessageKind kind;
    zmq::socket_t socket;
    std::uint64_t expected_sequence = 0;
    bool ended = false;
    // What every batch of a stream keeps: set by its first batch, checked
    // here once so no plugin has to.
    bool shaped = false;
    std::uint32_t channels = 0;
    double sample_rate_hz = 0;
    std::string unit;
  };
  struct Output {
    std::string stream;
    std::vector<zmq::socket_t> links;
    std::uint64_t sequence = 0;
    std::uint64_t samples = 0;
  };

  void run_source();
  void run_consumer();
  void handle(Input& input, const zmq::message_t& message);
  static void check_stream_constants(Input& input, const msg::Batch& batch,
                                     const std::string& where);
  void send_envelope(Output& output, zmq::message_t& message);
  void send_end_of_stream();
  Output* output_for(const std::string& port, MessageKind kind);

  std::string name_;
  NodeRole role_;
  const PluginInfo* info_;
  NodeInstance instance_;
  RunShared& shared_;
  std::vector<Input> inputs_;
  std::map<std::string, Output> outputs_;
  std::filesystem::path output_dir_;
  bool output_dir_ready_ = false;
  msg::Envelope scratch_;  // reused so decoding allocates nothing in steady state
};

}  // namespace driftflow
