// MonitorHub: which monitor nodes share a page, what a page shows of the
// streams its nodes add, the end of a run, and that its threads leave the
// stop signals to the thread that started the run.
#include "monitor_hub.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <nlohmann/json.hpp>
#include <thread>

#include "driftflow/run_thread.hpp"
#include "http_get.hpp"
#include "thread_masks.hpp"

namespace {

monitor::HubOptions options(const std::string& page, unsigned short port = 0) {
  monitor::HubOptions o;
  o.server.host = "127.0.0.1";
  o.server.port = port;
  o.page = page;
  o.graph = "g";
  return o;
}

nlohmann::json snapshot_of(const monitor::MonitorHub& hub) {
  const auto [status, body] = monitor_test::get(hub.server().port(), "/snapshot.json");
  EXPECT_EQ(status, 200u) << body;
  return nlohmann::json::parse(body);
}

TEST(MonitorHub, NodesOfOneRunShareAPageOtherRunsGetTheirOwn) {
  const auto a = monitor::MonitorHub::join(options("run-1"));
  const auto b = monitor::MonitorHub::join(options("run-1"));
  const auto c = monitor::MonitorHub::join(options("run-2"));
  const auto d = monitor::MonitorHub::join(options(""));
  const auto e = monitor::MonitorHub::join(options(""));
  EXPECT_TRUE(a.started);
  EXPECT_FALSE(b.started);  // only the first prints the address
  EXPECT_EQ(a.hub, b.hub);
  EXPECT_NE(a.hub, c.hub);
  EXPECT_NE(d.hub, e.hub);  // port 0 without a page: never shared
}

TEST(MonitorHub, APageShowsEveryStreamItsNodesAddAndEndsWithTheLastNode) {
  const auto joined = monitor::MonitorHub::join(options(""));
  auto& hub = *joined.hub;
  hub.member_joined();
  hub.member_joined();
  const auto accel = hub.add_stream("accel", false);
  const auto net = hub.add_stream("remote", true);
  const auto model = hub.add_model_stream("model");
  const std::string unit = "m/s^2";
  std::vector<double> values(100, 1.0);
  for (std::uint64_t k = 0; k < 10; ++k) {
    monitor::BatchView v;
    v.first_index = 100 * k;
    v.sample_rate_hz = 100;
    v.values = values;
    v.unit = &unit;
    hub.add_batch(accel, v, static_cast<std::int64_t>(k));
  }
  hub.add_model(model, {{"ar", {0.5}}});
  hub.end_stream(accel);
  EXPECT_FALSE(hub.member_finished().last);
  const auto last = hub.member_finished();
  EXPECT_TRUE(last.last);
  EXPECT_NE(last.summary.find("served 0 viewer(s)"), std::string::npos) << last.summary;
  hub.close_viewers(std::chrono::milliseconds(100));

  const auto j = snapshot_of(hub);
  EXPECT_TRUE(j["ended"].get<bool>());
  ASSERT_EQ(j["streams"].size(), 2u);
  EXPECT_EQ(j["streams"][accel]["name"], "accel");
  EXPECT_EQ(j["streams"][accel]["samples"], 1000);
  EXPECT_TRUE(j["streams"][accel]["ended"].get<bool>());
  EXPECT_EQ(j["streams"][net]["network"], true);
  // The last node waits for the queued batches to be analysed: the final
  // figures cover all of them.
  EXPECT_EQ(j["streams"][accel]["analysed_samples"].get<int>() +
                j["streams"][accel]["skipped_samples"].get<int>(),
            1000);
  EXPECT_EQ(j["models"][0]["stream"], "model");
  EXPECT_EQ(j["models"][0]["latest"]["ar"][0], 0.5);
}

TEST(MonitorHub, TextThatIsNotUtf8IsShownNotFatal) {
  const auto joined = monitor::MonitorHub::join(options(""));
  joined.hub->add_stream(
      "temp \xb0"
      "C",
      false);  // Latin-1 degree sign
  const auto j = snapshot_of(*joined.hub);
  EXPECT_EQ(j["streams"][0]["name"],
            "temp \xef\xbf\xbd"
            "C");  // U+FFFD
}

// A hub is made in a node's constructor, on the thread that builds the
// nodes and later takes the stop signals; its server and analysis threads
// must not take them (a signal there would interrupt their calls instead
// of reaching the handler that stops the run).
TEST(MonitorHub, ItsThreadsLeaveTheStopSignalsToTheRun) {
  using driftflow::testing::thread_masks;
  const driftflow::testing::StopSignalsTaken taken;
  const std::vector<long> before = thread_masks(SIGTERM).taking;
  const auto joined = monitor::MonitorHub::join(options(""));
  ASSERT_TRUE(joined.started);
  for (int signal : driftflow::kStopSignals) {
    for (long tid : thread_masks(signal).taking) {
      EXPECT_NE(std::find(before.begin(), before.end(), tid), before.end())
          << "thread " << tid << ", started with the hub, takes signal " << signal;
    }
  }
  EXPECT_GE(thread_masks(SIGTERM).blocking.size(), 2u) << "the server and the analysis thread";
}

}  // namespace
