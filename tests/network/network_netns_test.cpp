// Two hosts with their own addresses: two network namespaces joined by a
// veth pair (10.200.0.1/24 and 10.200.0.2/24), made here with `ip netns`.
// The capture graph runs in one, the processing graph in the other, and
// every sample of the ramp must arrive (row i holds i * 0.25). Needs root
// and iproute2; skipped with the reason otherwise. The namespaces are
// deleted and the processes killed however the test ends.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "link_helpers.hpp"

namespace {

using namespace nettest;

std::string find_ip() {
  for (const char* path : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (access(path, X_OK) == 0) return path;
  }
  return "";
}

// Runs `ip ARGS`, its output appended to `log`; true on exit code 0.
bool ip_command(const std::string& ip, std::vector<std::string> args,
                const std::filesystem::path& log) {
  args.insert(args.begin(), ip);
  const auto r = run_process(args);
  std::ofstream(log, std::ios::app) << r.out;
  return r.exit_code == 0;
}

// Namespaces left by an earlier run of this test that was killed before
// its teardown (a timeout): named driftflow_[ab]<pid>x<n> by a dead pid.
void delete_stale_namespaces(const std::string& ip, const std::filesystem::path& log) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/run/netns", ec)) {
    const std::string name = entry.path().filename().string();
    const std::string prefix = name.substr(0, 11);
    if (prefix != "driftflow_a" && prefix != "driftflow_b") continue;
    const std::string pid = name.substr(11, name.find('x') - 11);
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (std::filesystem::exists("/proc/" + pid, ec)) continue;
    ip_command(ip, {"netns", "delete", name}, log);
  }
}

// Two namespaces and a veth pair with unique names; destroyed with them.
class NamespacePair {
 public:
  NamespacePair(const std::string& ip, const std::filesystem::path& log) : ip_(ip), log_(log) {
    static int counter = 0;
    const std::string tag = std::to_string(getpid()) + "x" + std::to_string(counter++);
    a_ = "driftflow_a" + tag;
    b_ = "driftflow_b" + tag;
    // Interface names are limited to 15 characters.
    const std::string va = "dfa" + tag.substr(0, 11), vb = "dfb" + tag.substr(0, 11);
    made_a_ = run_ip({"netns", "add", a_});
    made_b_ = made_a_ && run_ip({"netns", "add", b_});
    ok_ =
        made_b_ &&
        run_ip({"link", "add", va, "netns", a_, "type", "veth", "peer", "name", vb, "netns", b_}) &&
        run_ip({"-n", a_, "addr", "add", "10.200.0.1/24", "dev", va}) &&
        run_ip({"-n", b_, "addr", "add", "10.200.0.2/24", "dev", vb}) &&
        run_ip({"-n", a_, "link", "set", va, "up"}) &&
        run_ip({"-n", b_, "link", "set", vb, "up"}) &&
        run_ip({"-n", a_, "link", "set", "lo", "up"}) &&
        run_ip({"-n", b_, "link", "set", "lo", "up"});
  }
  ~NamespacePair() {
    // Deleting a namespace destroys its end of the veth, and with it the pair.
    if (made_a_) run_ip({"netns", "delete", a_});
    if (made_b_) run_ip({"netns", "delete", b_});
  }
  NamespacePair(const NamespacePair&) = delete;
  NamespacePair& operator=(const NamespacePair&) = delete;

  bool ok() const { return ok_; }
  bool first_made() const { return made_a_; }
  const std::string& a() const { return a_; }
  const std::string& b() const { return b_; }

 private:
  bool run_ip(const std::vector<std::string>& args) { return ip_command(ip_, args, log_); }

  std::string ip_;
  std::filesystem::path log_;
  std::string a_, b_;
  bool made_a_ = false, made_b_ = false, ok_ = false;
};

// `ip netns exec NS driftflow run GRAPH --out OUT`, output to LOG. ip
// execs the command in place, so the pid is driftflow's.
Child run_in_namespace(const std::string& ip, const std::string& ns,
                       const std::filesystem::path& graph, const std::filesystem::path& out,
                       const std::filesystem::path& log) {
  return spawn(
      {ip, "netns", "exec", ns, DRIFTFLOW_CLI, "run", graph.string(), "--out", out.string()}, log);
}

TEST(NetworkNamespaces, CaptureAndProcessingOnTwoHostsGetEverySample) {
  if (geteuid() != 0) {
    GTEST_SKIP() << "needs root to create network namespaces (ip netns add); running as uid "
                 << geteuid();
  }
  const std::string ip = find_ip();
  if (ip.empty()) {
    GTEST_SKIP() << "iproute2 `ip` not found (apt-get install -y iproute2): cannot make "
                    "network namespaces";
  }
  constexpr std::uint64_t kSamples = 100000;
  const ScratchDir dir("netns");
  const auto setup_log = dir / "ip.log";
  delete_stale_namespaces(ip, setup_log);
  NamespacePair hosts(ip, setup_log);
  if (!hosts.first_made()) {
    GTEST_SKIP() << "`ip netns add` is not permitted here (no CAP_SYS_ADMIN or no netns "
                    "support): "
                 << read_text(setup_log);
  }
  ASSERT_TRUE(hosts.ok()) << "could not build the veth pair between the namespaces:\n"
                          << read_text(setup_log);

  write_ramp_csv(dir / "in.csv", kSamples);
  write_text(dir / "capture.pbtxt",
             capture_graph_text(dir / "in.csv", "  param { key: \"batch_size\" value: \"250\" }\n",
                                "tcp://10.200.0.1:*", "insecure: true"));
  // Declared after `hosts`: the processes die before the namespaces go.
  Child sender =
      run_in_namespace(ip, hosts.a(), dir / "capture.pbtxt", dir / "cap_out", dir / "capture.log");
  ASSERT_GT(sender.pid, 0) << "cannot start " << ip;
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_EQ(endpoint.rfind("tcp://10.200.0.1:", 0), 0u) << read_text(dir / "capture.log");
  write_text(dir / "process.pbtxt", process_graph_text(endpoint, "insecure: true"));
  Child receiver =
      run_in_namespace(ip, hosts.b(), dir / "process.pbtxt", dir / "run", dir / "process.log");
  ASSERT_GT(receiver.pid, 0) << "cannot start " << ip;

  ASSERT_EQ(wait_exit(receiver, std::chrono::seconds(60)), 0) << read_text(receiver.log);
  ASSERT_EQ(wait_exit(sender, std::chrono::seconds(30)), 0) << read_text(sender.log);
  const auto rows = read_sink_samples(dir / "run" / "out.csv");
  ASSERT_EQ(rows.size(), kSamples);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].index, i) << "row " << i;
    ASSERT_EQ(rows[i].value, static_cast<double>(i) * 0.25) << "row " << i;
  }
  const std::string received = read_text(dir / "run" / "network.json");
  EXPECT_EQ(json_field(received, "samples"), kSamples) << received;
  EXPECT_EQ(json_field(received, "gaps"), 0u) << received;
  // The processing graph really was on the other host: it reached the
  // capture host's veth address, which loopback in its namespace is not.
  EXPECT_NE(read_text(receiver.log).find("connecting to tcp://10.200.0.1:"), std::string::npos)
      << read_text(receiver.log);
}

}  // namespace
