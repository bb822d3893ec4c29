// Every bundled plugin with random parameter sets, each value inside its
// declared range (docs/reliability.md, class "in-range parameters"): the
// run validates and runs, or is refused naming the node, or is stopped by
// SIGINT within seconds; never a crash, a hang or a sanitizer report.
// Values are drawn toward the ends of their ranges, where sizes computed
// from them overflow; the seeds are fixed, so a failure reproduces.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "driftflow/description.hpp"
#include "driftflow/text.hpp"
#include "host/registry.hpp"
#include "plugin_harness.hpp"
#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

using namespace std::chrono_literals;

// array_source runs only when a program offers its array (the Python
// package): here it is refused at creation, naming the node.
const std::vector<std::string> kBundled = {
    "allan_sink",   "ar_kalman", "array_sink",    "array_source",        "centering",
    "combine",      "csv_sink",  "file_source",   "mems_sim_source",     "model_identifier",
    "monitor",      "null_sink", "pendulum_plot", "pendulum_subtractor", "resample",
    "serial_source"};
constexpr int kSetsPerPlugin = 5;

// The plugin with random parameters: each kept at its default half of the
// time, else drawn toward the ends of its range.
std::string graph_for(const PluginInfo& info, const std::filesystem::path& record,
                      std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  return testing::graph_around(info, record.string(), 4000, [&](const ParamSpec& spec) {
    if (unit(rng) < 0.5) return std::string();
    const double u = unit(rng);
    return testing::value_in_range(spec, u < 0.25 ? 1 : u < 0.5 ? 2 : 3, unit(rng));
  });
}

class ParamProperty : public ::testing::TestWithParam<std::string> {};

TEST_P(ParamProperty, RandomInRangeParametersRunOrAreRefusedNeverCrashOrHang) {
  const Registry registry({DRIFTFLOW_PLUGIN_DIR});
  const auto plugin = registry.find(GetParam());
  if (!plugin) GTEST_SKIP() << GetParam() << " not built in this tree";
  const testing::ScratchDir dir("rel_property_" + GetParam());
  std::string record;
  for (int i = 0; i < 3000; ++i) record += shortest_text(0.01 * std::sin(0.1 * i) - 9.8) + "\n";
  testing::write_text(dir / "record.csv", record);
  std::mt19937_64 rng(std::hash<std::string>{}(GetParam()));
  for (int set = 0; set < kSetsPerPlugin; ++set) {
    const std::string graph = graph_for(plugin->info(), dir / "record.csv", rng);
    testing::write_text(dir / "g.pbtxt", graph);
    testing::Child child = testing::spawn_cli(
        {"run", (dir / "g.pbtxt").string(), "--out", (dir / "out").string()}, dir / "log.txt");
    testing::ExitStatus status = testing::wait_status(child, 3s);
    bool interrupted = false;
    if (status.timed_out) {
      // Still running (a long simulated record, a paced source): a stop
      // request must end it promptly. wait_status killed it: start again
      // and interrupt instead.
      child = testing::spawn_cli(
          {"run", (dir / "g.pbtxt").string(), "--out", (dir / "out").string()}, dir / "log.txt");
      std::this_thread::sleep_for(1s);
      ::kill(child.pid, SIGINT);
      interrupted = true;
      status = testing::wait_status(child, 10s);
    }
    const std::string log = testing::read_text(dir / "log.txt");
    SCOPED_TRACE("set " + std::to_string(set) + "\n" + graph + log);
    ASSERT_FALSE(status.timed_out) << "still running 10 s after SIGINT";
    ASSERT_EQ(status.signal, 0) << "ended by signal " << status.signal;
    if (interrupted) {
      EXPECT_TRUE(status.exit_code == 0 || status.exit_code == 1 || status.exit_code == 130)
          << status.exit_code;
    } else {
      EXPECT_TRUE(status.exit_code == 0 || status.exit_code == 1 || status.exit_code == 2)
          << status.exit_code;
    }
    if (status.exit_code == 1 || status.exit_code == 2) {
      EXPECT_NE(log.find("node '"), std::string::npos) << "a refusal names the node";
    }
    EXPECT_EQ(log.find("runtime error"), std::string::npos) << "UBSan";
    EXPECT_EQ(log.find("Sanitizer"), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(Bundled, ParamProperty, ::testing::ValuesIn(kBundled),
                         [](const auto& info) { return info.param; });

TEST(ParamProperty, TheListCoversEveryBundledPlugin) {
  const Registry registry({DRIFTFLOW_PLUGIN_DIR});
  for (const auto& plugin : registry.all()) {
    if (plugin->file().parent_path() != std::filesystem::path(DRIFTFLOW_PLUGIN_DIR)) continue;
    EXPECT_NE(std::find(kBundled.begin(), kBundled.end(), plugin->info().name), kBundled.end())
        << plugin->info().name << " is not in the property test's list";
  }
}

// The example of the class: both sizes in range, their product past 2^31.
TEST(ParamProperty, ProductsOfSizesAreRefusedAtValidationWithBothParameters) {
  const testing::ScratchDir dir("rel_property_products");
  testing::write_text(dir / "x.f64", std::string(8192, '\0'));
  const std::string sim = R"(name: "p"
node { name: "sim" plugin: "mems_sim_source" output_stream: "s"
  param { key: "channels" value: "4096" } param { key: "batch_size" value: "524288" } }
node { name: "sink" plugin: "null_sink" input_stream: "s" }
)";
  testing::write_text(dir / "sim.pbtxt", sim);
  auto r = cli_with_test_plugins({"validate", (dir / "sim.pbtxt").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r,
                  "sim.pbtxt:2:1: node 'sim': bad simulator parameters: batch_size 524288 x "
                  "(channels 4096 + gyro_channels 0) = 2147483648 values per batch"))
      << r.out;
  const std::string file = R"(name: "f"
node { name: "source" plugin: "file_source" output_stream: "s"
  param { key: "path" value: ")" +
                           (dir / "x.f64").string() +
                           R"(" } param { key: "format" value: "f64" }
  param { key: "channels" value: "1024" } param { key: "batch_size" value: "1048576" } }
node { name: "sink" plugin: "null_sink" input_stream: "s" }
)";
  testing::write_text(dir / "file.pbtxt", file);
  r = cli_with_test_plugins({"run", (dir / "file.pbtxt").string(), "--out", (dir / "o").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r,
                  "file.pbtxt:2:1: node 'source': batch_size 1048576 x channels 1024 = "
                  "1073741824 values per batch, more than 16777216 (128 MiB): lower batch_size"))
      << r.out;
}

}  // namespace
}  // namespace driftflow::reliability
