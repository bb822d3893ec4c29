#include "process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "files.hpp"

extern char** environ;

namespace driftflow::testing {

namespace {

using Clock = std::chrono::steady_clock;

// This process's environment with `overrides` (NAME=VALUE) replacing or
// adding entries.
std::vector<std::string> environment_with(const std::vector<std::string>& overrides) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    const auto name = entry.substr(0, entry.find('=') + 1);
    bool replaced = false;
    for (const auto& o : overrides) replaced = replaced || o.rfind(name, 0) == 0;
    if (!replaced) env.push_back(entry);
  }
  env.insert(env.end(), overrides.begin(), overrides.end());
  return env;
}

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (auto& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

ExitStatus decode(int status) {
  ExitStatus s;
  if (WIFEXITED(status)) {
    s.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    s.signal = WTERMSIG(status);
    s.exit_code = 128 + s.signal;
  }
  return s;
}

// waitpid until `deadline`; the child is killed and reaped past it.
ExitStatus reap(pid_t pid, Clock::time_point deadline) {
  while (true) {
    int status = 0;
    const pid_t got = ::waitpid(pid, &status, WNOHANG);
    if (got == pid) return decode(status);
    if (got < 0 && errno != EINTR) return ExitStatus{-2, 0, false};
    if (Clock::now() >= deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return ExitStatus{-1, 0, true};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// A child that was started and has ended (a reaped one counts as neither).
bool ended(const Child* child) { return child != nullptr && child->pid > 0 && !running(*child); }

}  // namespace

ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options) {
  ProcessResult result;
  int out_pipe[2] = {-1, -1}, err_pipe[2] = {-1, -1};
  // Close-on-exec, so that no other child started meanwhile holds them
  // open and keeps this one's end of file from coming.
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  if (!options.merge_stderr && ::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    throw std::runtime_error("pipe failed");
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, options.merge_stderr ? out_pipe[1] : err_pipe[1], 2);
  if (!options.cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, options.cwd.c_str());
  std::vector<std::string> args = argv;
  std::vector<std::string> env = environment_with(options.env);
  auto c_args = c_strings(args);
  auto c_env = c_strings(env);
  pid_t pid = -1;
  const int spawned =
      ::posix_spawn(&pid, c_args[0], &actions, nullptr, c_args.data(), c_env.data());
  posix_spawn_file_actions_destroy(&actions);
  ::close(out_pipe[1]);
  if (err_pipe[1] >= 0) ::close(err_pipe[1]);
  if (spawned != 0) {
    ::close(out_pipe[0]);
    if (err_pipe[0] >= 0) ::close(err_pipe[0]);
    result.err = "cannot start " + argv.at(0) + ": " + std::strerror(spawned);
    result.out = result.err;
    return result;
  }

  const auto deadline = Clock::now() + options.deadline;
  std::array<pollfd, 2> fds{pollfd{out_pipe[0], POLLIN, 0}, pollfd{err_pipe[0], POLLIN, 0}};
  std::array<std::string*, 2> sinks{&result.out, &result.err};
  std::array<char, 65536> buffer{};
  int open_fds = err_pipe[0] >= 0 ? 2 : 1;
  while (open_fds > 0) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) break;
    const int ready = ::poll(fds.data(), fds.size(), static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) break;
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      const ssize_t got = ::read(fds[i].fd, buffer.data(), buffer.size());
      if (got > 0) {
        sinks[i]->append(buffer.data(), static_cast<std::size_t>(got));
      } else if (got == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;  // poll skips negative descriptors
        --open_fds;
      }
    }
  }
  for (auto& fd : fds) {
    if (fd.fd >= 0) ::close(fd.fd);
  }
  static_cast<ExitStatus&>(result) = reap(pid, deadline);
  if (result.timed_out) {
    (options.merge_stderr ? result.out : result.err) +=
        "\n[killed: still running after " + std::to_string(options.deadline.count()) + " ms]\n";
  }
  return result;
}

ProcessResult run_cli(const std::vector<std::string>& args, const ProcessOptions& options) {
  std::vector<std::string> argv{DRIFTFLOW_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_process(argv, options);
}

Child::Child(Child&& other) noexcept : pid(other.pid), log(std::move(other.log)) { other.pid = -1; }

Child& Child::operator=(Child&& other) noexcept {
  if (this != &other) {
    kill_hard(*this);
    pid = other.pid;
    log = std::move(other.log);
    other.pid = -1;
  }
  return *this;
}

Child::~Child() { kill_hard(*this); }

Child spawn(const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::vector<std::string> strings = args;
  auto argv = c_strings(strings);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  if (::posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return Child(pid, log);
}

Child spawn_cli(const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::vector<std::string> argv{DRIFTFLOW_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  Child child = spawn(argv, log);
  if (child.pid < 0) throw std::runtime_error("cannot start " DRIFTFLOW_CLI);
  return child;
}

ExitStatus wait_status(Child& child, std::chrono::milliseconds within) {
  if (child.pid <= 0) return ExitStatus{-2, 0, false};
  const ExitStatus status = reap(child.pid, Clock::now() + within);
  child.pid = -1;
  return status;
}

int wait_exit(Child& child, std::chrono::milliseconds within) {
  return wait_status(child, within).exit_code;
}

void kill_hard(Child& child) {
  if (child.pid <= 0) return;
  ::kill(child.pid, SIGKILL);
  int status = 0;
  ::waitpid(child.pid, &status, 0);
  child.pid = -1;
}

// WNOWAIT leaves an exited child a zombie, so wait_status() still gets
// its status.
bool running(const Child& child) {
  if (child.pid <= 0) return false;
  siginfo_t info{};
  if (::waitid(P_PID, static_cast<id_t>(child.pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0) {
    return false;
  }
  return info.si_pid == 0;
}

bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds within) {
  const auto deadline = Clock::now() + within;
  while (!done()) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

std::string wait_for(const std::filesystem::path& path, const std::string& needle,
                     const Child* child, std::chrono::milliseconds within) {
  std::string line;
  const auto found = [&] {
    const std::string text = read_text(path);
    const auto at = text.find(needle);
    if (at == std::string::npos) return false;
    const auto end = text.find('\n', at);
    line = text.substr(at, end == std::string::npos ? std::string::npos : end - at);
    return true;
  };
  wait_until(
      [&] {
        if (found()) return true;
        if (!ended(child)) return false;
        found();  // one last look: the line may have been written just before it exited
        return true;
      },
      within);
  return line;
}

bool wait_for_file(const std::filesystem::path& path, const Child* child,
                   std::chrono::milliseconds within) {
  const auto present = [&] {
    std::error_code ec;
    return std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) > 0;
  };
  return wait_until([&] { return present() || ended(child); }, within) && present();
}

}  // namespace driftflow::testing
