// driftflow: the command line. `driftflow VERB --help` explains each verb.
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <iostream>

#include "cli/verb.hpp"
#include "driftflow/run_thread.hpp"

namespace driftflow::cli {

std::vector<Verb>& verbs() {
  static std::vector<Verb> all;
  return all;
}

std::atomic<int>& stop_signal() {
  static std::atomic<int> signal{0};
  return signal;
}

}  // namespace driftflow::cli

namespace {

// Exit code of a run ended by a second stop signal, without draining: apart
// from 128 + signal, which says the results were written.
constexpr int kExitStoppedHard = 3;

void on_signal(int signal) {
  auto& stop = driftflow::cli::stop_signal();
  if (stop.load() != 0) {
    // Second Ctrl-C: the user does not want to wait for the drain.
    constexpr char kMessage[] = "driftflow: stopped at once by a second signal; nothing drained\n";
    [[maybe_unused]] const auto written = ::write(2, kMessage, sizeof kMessage - 1);
    ::_exit(kExitStoppedHard);
  }
  stop.store(signal);
}

void print_usage(std::ostream& out) {
  out << "driftflow " DRIFTFLOW_VERSION_TEXT
         " - dataflow graphs for inertial-sensor signal processing\n\n"
         "usage: driftflow VERB [options]   (driftflow VERB --help for details)\n\nverbs:\n";
  for (const auto& verb : driftflow::cli::verbs()) {
    out << "  " << verb.name << std::string(verb.name.size() < 10 ? 10 - verb.name.size() : 1, ' ')
        << verb.summary << '\n';
  }
  out << "\nexit codes: 0 success, 1 runtime failure, 2 usage or graph error,\n"
         "            129/130/143 stopped by SIGHUP/SIGINT/SIGTERM after draining,\n"
         "            3 stopped at once by a second signal\n";
}

}  // namespace

int main(int argc, char** argv) {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  // SIGINT, SIGTERM, and SIGHUP: a dropped ssh session is a request to
  // stop, as SIGTERM is.
  for (int signal : driftflow::kStopSignals) sigaction(signal, &action, nullptr);
  // A reader that goes away (`driftflow identify x | head`) makes writes
  // fail with EPIPE instead of killing the process before it cleans up.
  std::signal(SIGPIPE, SIG_IGN);
  // A file size limit (ulimit -f) reached is an error a write reports
  // (EFBIG), so the run fails naming the file instead of dumping core.
  std::signal(SIGXFSZ, SIG_IGN);

  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    print_usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? driftflow::cli::kExitUsage : driftflow::cli::kExitOk;
  }
  if (std::strcmp(argv[1], "--version") == 0) {
    std::cout << "driftflow " DRIFTFLOW_VERSION_TEXT "\n";
    return 0;
  }
  const std::string name = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const auto& verb : driftflow::cli::verbs()) {
    if (verb.name == name) {
      try {
        return verb.run(args);
      } catch (const std::exception& e) {
        std::cerr << "driftflow " << name << ": " << e.what() << '\n';
        return driftflow::cli::kExitFailure;
      }
    }
  }
  std::cerr << "driftflow: unknown verb '" << name << "'\n\n";
  print_usage(std::cerr);
  return driftflow::cli::kExitUsage;
}
