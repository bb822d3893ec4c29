// `driftflow run GRAPH --monitor`: the outputs equal a run without it, the
// live figures name the graph's streams while it runs, and bad addresses
// are refused with the option named.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "http_get.hpp"
#include "test_support.hpp"

namespace {

using namespace driftflow::testing;

const std::string kGraph = std::string(DRIFTFLOW_SOURCE_DIR) + "/graphs/static_drift_sim.pbtxt";

nlohmann::json without_run_block(nlohmann::json j) {
  j.erase("run");  // provenance: timestamps and the resolved graph's hash differ by design
  return j;
}

TEST(MonitorCli, OutputsAreTheSameWithAndWithoutTheMonitor) {
  ScratchDir dir("monitor_same");
  const std::vector<std::string> common = {"run", kGraph, "--set", "source.duration_s=60"};
  auto plain = common, watched = common;
  plain.insert(plain.end(), {"--out", (dir / "plain").string()});
  watched.insert(watched.end(), {"--out", (dir / "watched").string(), "--monitor", "127.0.0.1:0"});
  const auto a = run_cli(plain);
  ASSERT_EQ(a.exit_code, 0) << a.out;
  const auto b = run_cli(watched);
  ASSERT_EQ(b.exit_code, 0) << b.out;
  EXPECT_NE(b.out.find("monitor: open http://127.0.0.1:"), std::string::npos) << b.out;
  EXPECT_EQ(read_text(dir / "plain/filtered.csv"), read_text(dir / "watched/filtered.csv"));
  for (const char* result : {"allan.json", "kalman.json", "centering.json"}) {
    EXPECT_EQ(without_run_block(read_json(dir / "plain" / result)),
              without_run_block(read_json(dir / "watched" / result)))
        << result;
  }
}

TEST(MonitorCli, ShowsEveryStreamWhileTheGraphRuns) {
  ScratchDir dir("monitor_live");
  Child child =
      spawn_cli({"run", kGraph, "--out", (dir / "out").string(), "--set", "source.realtime=true",
                 "--set", "source.duration_s=4", "--set", "source.batch_size=20", "--set",
                 "kalman.q=0.0036", "--set", "kalman.r=0.0025", "--monitor", "0"},
                dir / "log.txt");
  const std::string line = wait_for(dir / "log.txt", "monitor: open ", &child);
  std::smatch port;
  ASSERT_TRUE(std::regex_search(line, port, std::regex(":([0-9]+)/"))) << line;
  const auto monitor_port = static_cast<unsigned short>(std::stoi(port[1]));
  nlohmann::json snapshot;
  // centering "all" holds the record until it ends, so only the source's
  // stream flows during the run. (q and r are given: 4 s of this record
  // are too short to estimate them.)
  ASSERT_TRUE(wait_until([&] {
    const auto [status, body] = monitor_test::get(monitor_port, "/snapshot.json");
    if (status != 200) return false;
    snapshot = nlohmann::json::parse(body);
    for (const auto& s : snapshot["streams"]) {
      if (s["name"] == "accel" && s["samples"].get<int>() >= 100) return true;
    }
    return false;
  })) << snapshot.dump();
  EXPECT_EQ(snapshot["graph"], "static_drift_sim");
  // Every stream of the graph is listed from the start, those held back
  // by the centering node (mode all) as not started yet.
  std::set<std::string> names;
  for (const auto& s : snapshot["streams"]) names.insert(s["name"].get<std::string>());
  EXPECT_EQ(names, (std::set<std::string>{"accel", "centered", "filtered"}));
  for (const auto& s : snapshot["streams"]) {
    if (s["name"] != "accel") {
      EXPECT_EQ(s["samples"], 0) << s["name"];
    }
  }
  EXPECT_FALSE(snapshot["ended"].get<bool>());
  const auto& accel = snapshot["streams"][0];
  EXPECT_EQ(accel["unit"], "m/s^2");
  EXPECT_EQ(accel["nominal_rate_hz"], 100.0);
  EXPECT_EQ(accel["gaps"]["count"], 0);
  EXPECT_EQ(monitor_test::get(monitor_port, "/").first, 200u);
  EXPECT_EQ(wait_exit(child), 0) << read_text(dir / "log.txt");
  EXPECT_NE(read_text(dir / "log.txt").find("] served "), std::string::npos);
}

TEST(MonitorCli, BadAddressIsRefusedBeforeAnythingRuns) {
  ScratchDir dir("monitor_bad");
  const auto r = run_cli({"run", kGraph, "--out", dir.string(), "--monitor", "example.org:80"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--monitor"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'example.org' is not an IP address"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "filtered.csv"));
}

TEST(MonitorCli, PortInUseFailsTheRunNamingTheAddress) {
  ScratchDir dir("monitor_busy");
  Child first =
      spawn_cli({"run", kGraph, "--out", (dir / "a").string(), "--set", "source.realtime=true",
                 "--set", "source.duration_s=20", "--monitor", "0"},
                dir / "a.txt");
  const std::string line = wait_for(dir / "a.txt", "monitor: open ", &first);
  std::smatch port;
  ASSERT_TRUE(std::regex_search(line, port, std::regex(":([0-9]+)/"))) << line;
  const auto r = run_cli(
      {"run", kGraph, "--out", (dir / "b").string(), "--monitor", "127.0.0.1:" + port[1].str()});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("cannot listen on 127.0.0.1:" + port[1].str()), std::string::npos) << r.out;
  kill_hard(first);
}

}  // namespace
