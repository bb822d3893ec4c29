// Plugins that fail, through `driftflow run`: a throw in the constructor,
// in processing and at end of stream stops the graph with exit code 1 and
// the node's name; a result file from an earlier run is never touched, and
// what a sink had when the graph failed is kept as FILE.partial among the
// failed run's files (OUT/failed-run/, never published).
// In-process versions: tests/framework/engine_test.cpp (Engine.*).
#include "driftflow/abi.hpp"
#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

const std::string kChain = R"(name: "faulty"
node { name: "src" plugin: "test_counter" output_stream: "a"
       param { key: "samples" value: "1000" } param { key: "batch_size" value: "10" } }
node { name: "mid" plugin: "test_fault" input_stream: "a" output_stream: "b" }
node { name: "sink" plugin: "csv_sink" input_stream: "b" param { key: "report_file" value: "r.csv" } }
)";

// Row i of a csv_sink file of test_counter samples holds "i,time,i".
std::size_t gapless_rows(const std::filesystem::path& file) {
  const auto rows = testing::read_sink_csv(file);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != 1 || rows[i][0] != static_cast<double>(i)) return SIZE_MAX;
  }
  return rows.size();
}

class PluginFaultCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto good = run_graph_text(dir_, kChain);
    ASSERT_EQ(good.exit_code, 0) << good.out;
    earlier_ = testing::read_text(dir_ / "out" / "r.csv");
    ASSERT_EQ(gapless_rows(dir_ / "out" / "r.csv"), 1000u);
  }
  void expect_earlier_result_intact() {
    EXPECT_EQ(testing::read_text(dir_ / "out" / "r.csv"), earlier_) << "the earlier result changed";
    EXPECT_FALSE(std::filesystem::exists(dir_ / "out" / "r.csv.tmp"));
  }
  const testing::ScratchDir dir_{"rel_plugin_fault"};
  std::string earlier_;
};

TEST_F(PluginFaultCli, ThrowInConstructorStopsBeforeAnyThreadAndLeavesNoFile) {
  const auto r = run_graph_text(dir_, kChain, {"--set", "mid.fail_in=constructor"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r,
                  "driftflow: graph 'faulty' failed: node 'mid': cannot create node: injected "
                  "fault in constructor"))
      << r.out;
  expect_earlier_result_intact();
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out" / "failed-run" / "r.csv.partial"));
}

TEST_F(PluginFaultCli, ThrowInProcessingKeepsWhatArrivedAsPartial) {
  const auto r = run_graph_text(
      dir_, kChain,
      {"--set", "src.samples=100000", "--set", "mid.fail_in=batch", "--set", "mid.after=500"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(
      has(r, "driftflow: graph 'faulty' failed: node 'mid': injected fault after 510 samples"))
      << r.out;
  expect_earlier_result_intact();
  // mid passed on 500 samples before it threw; the sink keeps a gapless
  // prefix of those it had taken off the link when the graph stopped (it
  // may have taken none: then there is no file at all).
  if (std::filesystem::exists(dir_ / "out" / "failed-run" / "r.csv.partial")) {
    EXPECT_LE(gapless_rows(dir_ / "out" / "failed-run" / "r.csv.partial"), 500u);
  }
}

TEST_F(PluginFaultCli, ThrowAtEndOfStreamNeverPublishesTheResult) {
  const auto r = run_graph_text(dir_, kChain, {"--set", "mid.fail_in=finish"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(
      has(r, "driftflow: graph 'faulty' failed: node 'mid': injected fault at end of stream"))
      << r.out;
  expect_earlier_result_intact();
  // Every sample was sent to the sink, but not the end of stream: whatever
  // it had taken off the link when the graph stopped is only a partial.
  if (std::filesystem::exists(dir_ / "out" / "failed-run" / "r.csv.partial")) {
    EXPECT_LE(gapless_rows(dir_ / "out" / "failed-run" / "r.csv.partial"), 1000u);
  }
}

TEST(PluginAbiCli, LibraryOfAnotherAbiIsListedAsRefusedAndNeverUsed) {
  const auto list = testing::run_cli({"plugins", "--plugin-path", BAD_PLUGIN_DIR});
  EXPECT_EQ(list.exit_code, 0) << list.out;
  EXPECT_TRUE(has(list, "wrong_abi.so: plugin ABI version 999, this driftflow expects " +
                            std::to_string(kAbiVersion) +
                            " (rebuild the plugin against this driftflow)"))
      << list.out;
  EXPECT_TRUE(has(list, "no_abi.so: not a driftflow plugin (no driftflow_abi_version symbol)"))
      << list.out;
  EXPECT_TRUE(has(list, "no_factory.so: missing export driftflow_describe")) << list.out;
  // The good plugins on the same path still load.
  EXPECT_TRUE(has(list, "null_sink")) << list.out;
}

}  // namespace
}  // namespace driftflow::reliability
