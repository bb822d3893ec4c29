#include "process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace nettest {

Child spawn(std::vector<std::string> args, const std::filesystem::path& log) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  Child child;
  child.log = log;
  if (posix_spawn(&child.pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
    child.pid = -1;
  }
  posix_spawn_file_actions_destroy(&actions);
  return child;
}

Child run_graph(const std::filesystem::path& graph, const std::filesystem::path& out,
                const std::filesystem::path& log) {
  Child child = spawn({DRIFTFLOW_CLI, "run", graph.string(), "--out", out.string()}, log);
  if (child.pid < 0) throw std::runtime_error("cannot start " DRIFTFLOW_CLI);
  return child;
}

int wait_exit(Child& child) {
  int status = 0;
  if (child.pid <= 0) return -1;
  waitpid(child.pid, &status, 0);
  child.pid = -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + WTERMSIG(status);
}

void kill_hard(Child& child) {
  if (child.pid <= 0) return;
  kill(child.pid, SIGKILL);
  wait_exit(child);
}

// WNOWAIT leaves an exited child a zombie, so wait_exit() still gets its
// status.
bool running(const Child& child) {
  if (child.pid <= 0) return false;
  siginfo_t info{};
  if (waitid(P_PID, static_cast<id_t>(child.pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0) {
    return false;
  }
  return info.si_pid == 0;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string wait_for(const std::filesystem::path& path, const std::string& needle,
                     const Child* child) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string text = read_text(path);
    if (auto at = text.find(needle); at != std::string::npos) {
      const auto end = text.find('\n', at);
      return text.substr(at, end == std::string::npos ? std::string::npos : end - at);
    }
    if (child != nullptr && child->pid > 0 && !running(*child)) {
      // One last look: the line may have been written just before exit.
      const std::string last = read_text(path);
      if (auto at = last.find(needle); at != std::string::npos) {
        return last.substr(at, last.find('\n', at) - at);
      }
      return "";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return "";
}

bool wait_for_file(const std::filesystem::path& path, const Child* child) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (std::chrono::steady_clock::now() < deadline) {
    std::error_code ec;
    if (std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) > 0) return true;
    if (child != nullptr && child->pid > 0 && !running(*child)) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::path(DRIFTFLOW_BINARY_DIR) / "test_network" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

void write_ramp_csv(const std::filesystem::path& path, std::size_t samples) {
  std::string text = "value\n";
  text.reserve(samples * 12);
  for (std::size_t i = 0; i < samples; ++i) {
    text += std::to_string(i / 4);
    static const char* quarters[] = {"", ".25", ".5", ".75"};
    text += quarters[i % 4];
    text += '\n';
  }
  write_text(path, text);
}

std::vector<Row> read_sink_csv(const std::filesystem::path& path) {
  std::vector<Row> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const auto first = line.find(',');
    const auto second = line.find(',', first + 1);
    // csv_sink writes the index as an integer and values in shortest exact form.
    rows.push_back({static_cast<std::uint64_t>(std::stod(line.substr(0, first))),
                    std::stod(line.substr(second + 1))});
  }
  return rows;
}

}  // namespace nettest
