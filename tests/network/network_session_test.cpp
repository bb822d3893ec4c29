// Network sessions are never spliced (docs/reliability.md, class "network
// sessions"): a sender restarted mid-stream (a new session whose indices
// start at 0 again) ends the receiving run's stream at the break, reported
// in the log, network.json and run.json; a second receiving graph with a
// peer_id already connected is refused instead of starving the first; a
// state file is checked against the first samples that arrive, and a
// malformed one is refused.
#include <gtest/gtest.h>

#include <regex>

#include "link_helpers.hpp"

namespace {

using namespace nettest;
namespace fs = std::filesystem;

bool logged(const Child& child, const std::string& text) {
  return read_text(child.log).find(text) != std::string::npos;
}

TEST(NetworkSession, ARestartedSenderEndsTheStreamAtTheBreakInsteadOfSplicingItsNewSession) {
  constexpr std::size_t kSamples = 400000;
  const ScratchDir dir("session_break");
  fs::create_directories(dir / "first");
  fs::create_directories(dir / "second");
  Child first = start_capture(dir / "first", kSamples, paced(20000, 100),
                              "insecure: true replay_seconds: 60");
  const std::string endpoint = bound_endpoint(first);
  ASSERT_FALSE(endpoint.empty()) << read_text(first.log);
  write_text(dir / "process.pbtxt", process_graph_text(endpoint, "insecure: true"));
  Child receiver = run_graph(dir / "process.pbtxt", dir / "run", dir / "process.log");
  ASSERT_TRUE(wait_until([&] { return fs::exists(staged_path(dir / "run", "out.csv.tmp")); }))
      << read_text(receiver.log);
  kill_hard(first);
  // The same capture started again on the same port: a new session, from sample 0.
  Child second = start_capture(dir / "second", kSamples, paced(20000, 100),
                               "insecure: true replay_seconds: 60", endpoint);
  ASSERT_EQ(wait_exit(receiver, std::chrono::seconds(60)), 0) << read_text(receiver.log);
  kill_hard(second);

  const std::string log = read_text(receiver.log);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      log, m,
      std::regex("producer '([^']+)' came back with a new session \\(a restarted sender\\) after "
                 "sample ([0-9]+) of the one this run was receiving; a run never mixes two "
                 "sessions, so its part of stream 'raw' ends at sample [0-9]+")))
      << log;
  const std::uint64_t end = std::stoull(m[2]);
  ASSERT_GT(end, 0u);
  ASSERT_LT(end, kSamples) << "the first sender was killed before the end";
  // The sink holds exactly the first session's samples [0, end): no index
  // restarts at 0 in the middle.
  expect_ramp(read_sink_samples(dir / "run" / "out.csv"), 0, end);
  const auto network = read_json(dir / "run" / "network.json");
  ASSERT_TRUE(network.contains("network")) << network.dump();
  const auto& breaks = network["network"][0]["session_breaks"];
  ASSERT_EQ(breaks.size(), 1u) << network.dump(1);
  EXPECT_EQ(breaks[0]["producer"], m[1].str());
  EXPECT_EQ(breaks[0]["end"], end);
  const auto run = read_json(dir / "run" / "run.json");
  EXPECT_EQ(run["status"], "partial");
  ASSERT_EQ(run["partial"].size(), 1u);
  EXPECT_NE(run["partial"][0].get<std::string>().find("stream 'raw': producer '" + m[1].str() +
                                                      "' came back with a new session"),
            std::string::npos)
      << run.dump(1);
}

TEST(NetworkSession, ASecondReceiverWithAPeerIdAlreadyConnectedIsRefusedAndTheFirstGetsAll) {
  // 10 s: the second receiver is started well before the stream ends.
  constexpr std::size_t kSamples = 200000;
  const ScratchDir dir("session_dup");
  Child sender =
      start_capture(dir, kSamples, paced(20000, 100), "insecure: true replay_seconds: 60");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(sender.log);
  write_text(dir / "process.pbtxt",
             process_graph_text(endpoint, "insecure: true peer_id: \"lab\""));
  Child one = run_graph(dir / "process.pbtxt", dir / "one", dir / "one.log");
  ASSERT_TRUE(wait_until([&] { return logged(sender, "receiver 'lab' attached"); }))
      << read_text(sender.log);
  Child two = run_graph(dir / "process.pbtxt", dir / "two", dir / "two.log");
  EXPECT_EQ(wait_exit(two), 1) << read_text(two.log);
  EXPECT_TRUE(logged(two, "refused by the sender at " + endpoint +
                              ": a receiver with peer_id 'lab' is already connected to stream "
                              "'raw' (two receiving graphs with one peer_id?); give each its own "
                              "(network.raw.peer_id)"))
      << read_text(two.log);
  ASSERT_EQ(wait_exit(one), 0) << read_text(one.log);
  ASSERT_EQ(wait_exit(sender), 0) << read_text(sender.log);
  expect_ramp(read_sink_samples(dir / "one" / "out.csv"), 0, kSamples);
}

// What a receiver saved in its state file: "producer<TAB>session sequence sample".
struct SavedPosition {
  std::string producer;
  std::uint64_t session = 0, sequence = 0, sample = 0;
  std::string text(std::uint64_t next_sample) const {
    return producer + "\t" + std::to_string(session) + " " + std::to_string(sequence) + " " +
           std::to_string(next_sample) + "\n";
  }
};

SavedPosition parse_position(const std::string& saved) {
  std::smatch m;
  SavedPosition p;
  if (std::regex_search(saved, m, std::regex("\n([^\t\n]+)\t([0-9]+) ([0-9]+) ([0-9]+)"))) {
    p = {m[1], std::stoull(m[2]), std::stoull(m[3]), std::stoull(m[4])};
  }
  return p;
}

// The position a receiver killed mid-stream (past sample 1000) left in `state`.
SavedPosition saved_position(const fs::path& dir, const fs::path& state) {
  Child first = run_graph(dir / "process.pbtxt", dir / "run0", dir / "process0.log");
  EXPECT_TRUE(wait_until([&] { return parse_position(read_text(state)).sample > 1000; }))
      << read_text(first.log);
  kill_hard(first);
  const SavedPosition p = parse_position(read_text(state));
  EXPECT_FALSE(p.producer.empty()) << read_text(state);
  return p;
}

TEST(NetworkSession, AStateFileWhosePositionDoesNotMatchWhatArrivesIsReported) {
  constexpr std::size_t kSamples = 100000;
  const ScratchDir dir("session_state");
  Child sender =
      start_capture(dir, kSamples, paced(20000, 100), "insecure: true replay_seconds: 60");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(sender.log);
  const auto state = dir / "position.state";
  write_text(dir / "process.pbtxt",
             process_graph_text(endpoint, "insecure: true state_file: \"" + state.string() + "\""));
  const SavedPosition saved = saved_position(dir, state);
  const std::uint64_t sample = saved.sample;
  ASSERT_GT(sample, 200u);

  // A saved position past what the sender sends at that sequence: not this
  // stream's file. Refused.
  write_text(state, saved.text(sample + 100));
  Child refused = run_graph(dir / "process.pbtxt", dir / "run1", dir / "process1.log");
  EXPECT_EQ(wait_exit(refused), 1) << read_text(refused.log);
  EXPECT_TRUE(
      logged(refused, "state file " + state.string() + ": the saved position of producer '" +
                          saved.producer + "' says sample " + std::to_string(sample + 100) +
                          " comes next, but its sequence " + std::to_string(saved.sequence) +
                          " starts at sample " + std::to_string(sample) +
                          ": the file is not this stream's position"))
      << read_text(refused.log);

  // A saved position behind it: the samples in between are reported as
  // the exact missing range, and the rest arrives.
  write_text(state, saved.text(sample - 200));
  Child resumed = run_graph(dir / "process.pbtxt", dir / "run2", dir / "process2.log");
  ASSERT_EQ(wait_exit(resumed), 0) << read_text(resumed.log);
  ASSERT_EQ(wait_exit(sender), 0) << read_text(sender.log);
  EXPECT_EQ(reported_gaps(read_text(resumed.log)), (std::vector<Range>{{sample - 200, sample}}))
      << read_text(resumed.log);
  const std::string network = read_text(dir / "run2" / "network.json");
  EXPECT_EQ(json_gap_ranges(network), (std::vector<Range>{{sample - 200, sample}})) << network;
  expect_ramp(read_sink_samples(dir / "run2" / "out.csv"), sample, kSamples);
}

TEST(NetworkSession, AMalformedStateFileIsRefusedWithTheLine) {
  const ScratchDir dir("session_malformed");
  const auto state = dir / "position.state";
  write_text(dir / "process.pbtxt",
             process_graph_text("tcp://127.0.0.1:9",
                                "insecure: true state_file: \"" + state.string() + "\""));
  for (const std::string line :
       {"host/capture/raw\t-1 -1 -1", "host/capture/raw\t1 2 3 junk", "host/capture/raw\t1 2",
        "host/capture/raw\t1  2 3", "\t1 2 3", "host/capture/raw 1 2 3"}) {
    write_text(state, "# driftflow receiver position of stream 'raw'\n" + line + "\n");
    const auto r =
        run_cli({"run", (dir / "process.pbtxt").string(), "--out", (dir / "out").string()});
    EXPECT_EQ(r.exit_code, 1) << line << ": " << r.out;
    EXPECT_NE(r.out.find(state.string() +
                         ":2: expected 'producer<TAB>session next_sequence next_sample' (three "
                         "unsigned integers), got '" +
                         line + "'"),
              std::string::npos)
        << r.out;
    EXPECT_EQ(read_text(state), "# driftflow receiver position of stream 'raw'\n" + line + "\n");
  }
}

}  // namespace
