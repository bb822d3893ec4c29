// The unit is part of a stream's contract between hosts (docs/network.md):
// a processing graph whose binding states the unit it was written for
// refuses a capture that sends another, at the first batch, naming both
// units and what to set; nothing is published as a result.
#include <gtest/gtest.h>

#include "link_helpers.hpp"

namespace {

using namespace nettest;
namespace fs = std::filesystem;

TEST(NetworkUnits, AReceiverWhoseBindingStatesAUnitRefusesAStreamInAnother) {
  const ScratchDir dir("network_unit");
  Child sender = start_capture(dir, 2000, "  param { key: \"unit\" value: \"g\" }\n",
                               "insecure: true replay_seconds: 60");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(sender.log);
  write_text(dir / "process.pbtxt", process_graph_text(endpoint, "insecure: true unit: \"m/s^2\""));
  Child receiver = run_graph(dir / "process.pbtxt", dir / "run", dir / "process.log");
  EXPECT_EQ(wait_exit(receiver), 1) << read_text(receiver.log);
  kill_hard(sender);
  const std::string log = read_text(receiver.log);
  EXPECT_NE(log.find("node 'sink': input 'in' (stream 'raw'): the stream carries 'g' but the "
                     "graph says it carries 'm/s^2'; set network.raw.unit"),
            std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(dir / "run" / "out.csv"));
  EXPECT_FALSE(fs::exists(dir / "run" / "run.json"));
}

// Without a stated unit the receiving graph still checks what its ports
// accept: a stream in LSB into an Allan sink stops at the first batch.
TEST(NetworkUnits, AReceivedStreamWithoutAStatedUnitIsCheckedAgainstThePortsAtItsFirstBatch) {
  // The ThreadSanitizer build builds the network tests' plugins only.
  if (!fs::exists(fs::path(DRIFTFLOW_PLUGIN_DIR) / "allan_sink.so")) {
    GTEST_SKIP() << "allan_sink not built in this tree";
  }
  const ScratchDir dir("network_unit_ports");
  Child sender = start_capture(dir, 2000, "  param { key: \"unit\" value: \"LSB\" }\n",
                               "insecure: true replay_seconds: 60");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(sender.log);
  write_text(dir / "process.pbtxt",
             "name: \"process\"\n"
             "node { name: \"allan\" plugin: \"allan_sink\" input_stream: \"in:raw\" }\n"
             "network { stream: \"raw\" endpoint: \"" +
                 endpoint + "\" insecure: true }\n");
  Child receiver = run_graph(dir / "process.pbtxt", dir / "run", dir / "process.log");
  EXPECT_EQ(wait_exit(receiver), 1) << read_text(receiver.log);
  kill_hard(sender);
  const std::string log = read_text(receiver.log);
  EXPECT_NE(log.find("node 'allan': input 'in' (stream 'raw') expects values in a physical "
                     "unit, not raw counts (LSB, counts) but the stream carries 'LSB'"),
            std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(dir / "run" / "allan.json"));
}

}  // namespace
