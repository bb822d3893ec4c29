#pragma once
// Running programs from a test: the driftflow CLI (or any program) with
// its arguments, no shell in between, and a deadline after which it is
// killed, so that a hung child fails its test with what it printed instead
// of stalling the whole suite. Foreground runs capture stdout and stderr;
// background children write them to a log file the test can watch.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace driftflow::testing {

// Long enough for the slowest CLI run under the sanitizers, short of the
// ctest timeout (tests/CMakeLists.txt) so the test still reports.
inline constexpr std::chrono::seconds kProcessDeadline{300};
// How long a test waits for a line or a file to appear.
inline constexpr std::chrono::seconds kWaitDeadline{15};

struct ExitStatus {
  // The exit code, 128 + signal when a signal ended it (as a shell says),
  // -1 when it could not be started or was killed at the deadline.
  int exit_code = -1;
  int signal = 0;  // the signal that ended it, 0 when it exited
  bool timed_out = false;
};

struct ProcessResult : ExitStatus {
  std::string out;  // stdout, and stderr interleaved with it when merged
  std::string err;  // stderr when kept apart
};

struct ProcessOptions {
  std::filesystem::path cwd{};     // empty: this process's
  std::vector<std::string> env{};  // NAME=VALUE, set on top of this environment
  bool merge_stderr = true;
  std::chrono::milliseconds deadline = kProcessDeadline;
};

// Runs argv[0] (a path: no PATH search, no shell) with argv, stdin from
// /dev/null, and waits for it to end or for the deadline.
ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options = {});

// The driftflow executable of this build with `args`.
ProcessResult run_cli(const std::vector<std::string>& args, const ProcessOptions& options = {});

// A program running in the background with stdout and stderr in `log`.
// Killed (SIGKILL) and reaped when the handle goes, however the test
// leaves its scope, so no failed assertion leaves a process behind.
struct Child {
  pid_t pid = -1;  // -1: not started, or already reaped
  std::filesystem::path log;

  Child() = default;
  Child(pid_t p, std::filesystem::path l) : pid(p), log(std::move(l)) {}
  Child(Child&& other) noexcept;
  Child& operator=(Child&& other) noexcept;
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child();
};

// Starts args[0] (a path) with args; pid -1 when it cannot be started.
Child spawn(const std::vector<std::string>& args, const std::filesystem::path& log);
// `driftflow ARGS`, stdout and stderr to LOG; throws when it cannot start.
Child spawn_cli(const std::vector<std::string>& args, const std::filesystem::path& log);

// Waits for the child to end, at most `within`: then it is killed and
// timed_out set. Not started or not our child: exit_code -2.
ExitStatus wait_status(Child& child, std::chrono::milliseconds within = kProcessDeadline);
// wait_status(...).exit_code.
int wait_exit(Child& child, std::chrono::milliseconds within = kProcessDeadline);
void kill_hard(Child& child);      // SIGKILL and reap
bool running(const Child& child);  // does not reap

// Polls `done` every few milliseconds: true once it holds, false when
// `within` has passed first.
bool wait_until(const std::function<bool()>& done,
                std::chrono::milliseconds within = kWaitDeadline);
// Polls `path` until it contains `needle` (or the child ended, or the
// deadline passed): the text from the needle to the end of its line, or "".
std::string wait_for(const std::filesystem::path& path, const std::string& needle,
                     const Child* child = nullptr,
                     std::chrono::milliseconds within = kWaitDeadline);
// Polls until `path` exists and is not empty (or the child ended, or the
// deadline passed).
bool wait_for_file(const std::filesystem::path& path, const Child* child = nullptr,
                   std::chrono::milliseconds within = kWaitDeadline);

}  // namespace driftflow::testing
