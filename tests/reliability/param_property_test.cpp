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
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "driftflow/description.hpp"
#include "driftflow/text.hpp"
#include "host/registry.hpp"
#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

using namespace std::chrono_literals;

const std::vector<std::string> kBundled = {
    "allan_sink",          "ar_kalman",       "centering",        "combine",   "csv_sink",
    "file_source",         "mems_sim_source", "model_identifier", "null_sink", "pendulum_plot",
    "pendulum_subtractor", "resample",        "serial_source"};
constexpr int kSetsPerPlugin = 5;

// A value of `spec` drawn from its declared range: an end, or a point
// spread evenly in magnitude between them; empty to keep the default.
std::string draw(const ParamSpec& spec, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (spec.type == ParamType::kBool) return unit(rng) < 0.5 ? "true" : "false";
  if (!spec.choices.empty()) {
    return spec
        .choices[static_cast<std::size_t>(unit(rng) * spec.choices.size()) % spec.choices.size()];
  }
  if (spec.type != ParamType::kInt && spec.type != ParamType::kDouble) return {};
  const double lo = spec.min.value_or(spec.type == ParamType::kInt ? -1e9 : -1e12);
  const double hi = spec.max.value_or(spec.type == ParamType::kInt ? 1e12 : 1e12);
  double v = 0.0;
  const double pick = unit(rng);
  if (pick < 0.25) {
    v = lo;
  } else if (pick < 0.5) {
    v = hi;
  } else if (lo > 0.0) {  // log-uniform
    v = std::exp(std::log(lo) + unit(rng) * (std::log(hi) - std::log(lo)));
  } else {
    v = lo + unit(rng) * (hi - lo);
  }
  if (spec.type == ParamType::kInt) {
    v = std::clamp(std::round(v), std::ceil(lo), std::floor(hi));
    return std::to_string(static_cast<long long>(v));
  }
  return shortest_text(std::clamp(v, lo, hi));
}

std::string param_line(const std::string& key, const std::string& value) {
  return " param { key: \"" + key + "\" value: \"" + value + "\" }";
}

// The plugin as node "x" with random parameters, fed by a short simulated
// stream on every sample input, its sample outputs into null sinks.
std::string graph_for(const PluginInfo& info, const std::filesystem::path& record,
                      std::mt19937_64& rng) {
  std::string node = "node { name: \"x\" plugin: \"" + info.name + "\"";
  std::string rest;
  bool feeds = false;
  for (const auto& port : info.ports) {
    if (port.kind != MessageKind::kBatch) continue;
    if (port.direction == PortDirection::kInput) {
      node += " input_stream: \"" + port.name + ":sim\"";
      feeds = true;
    } else {
      node += " output_stream: \"" + port.name + ":out_" + port.name + "\"";
      rest += "node { name: \"sink_" + port.name + "\" plugin: \"null_sink\" input_stream: \"out_" +
              port.name + "\"" + param_line("quiet", "true") + " }\n";
    }
  }
  for (const auto& spec : info.params) {
    std::string value;
    if (spec.name == "path" || spec.name == "device") {
      value = record.string();  // serial_source reads a plain file like a port
    } else if (std::uniform_real_distribution<double>(0, 1)(rng) < 0.5) {
      value = draw(spec, rng);
    }
    if (!value.empty()) node += param_line(spec.name, value);
  }
  node += " }\n";
  if (feeds) {
    rest += "node { name: \"sim\" plugin: \"mems_sim_source\" output_stream: \"sim\"" +
            param_line("samples", "4000") + param_line("batch_size", "256") +
            param_line("white_density", "0.002") + param_line("ar_phi", "0.9") +
            param_line("ar_sigma", "0.001") + param_line("seed", "3") + " }\n";
  }
  return "name: \"property\"\n" + node + rest;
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
    if (std::getenv("DRIFTFLOW_PROPERTY_LOG"))
      std::cerr << graph << log << "exit " << status.exit_code << "\n\n";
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
