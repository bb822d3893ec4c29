#pragma once
// Child processes and files for the network tests: a driftflow run with
// its stderr in a file, waiting for a line to appear, reading a CSV back.
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace nettest {

// Length of the long streams: ThreadSanitizer runs these graphs some 50
// times slower, and the races it looks for do not need the volume.
constexpr std::uint64_t stream_samples(std::uint64_t normal) {
#if defined(__SANITIZE_THREAD__)
  return normal / 10;
#else
  return normal;
#endif
}

struct Child {
  pid_t pid = -1;
  std::filesystem::path log;
};

// Starts args[0] (a path) with args, stdout and stderr to LOG; pid -1 when
// it cannot be started.
Child spawn(std::vector<std::string> args, const std::filesystem::path& log);
// `driftflow run GRAPH --out OUT`, stdout and stderr to LOG.
Child run_graph(const std::filesystem::path& graph, const std::filesystem::path& out,
                const std::filesystem::path& log);
int wait_exit(Child& child);       // exit code, or 128 + signal
void kill_hard(Child& child);      // SIGKILL and reap
bool running(const Child& child);  // does not reap

std::string read_text(const std::filesystem::path& path);
// Polls `path` until it contains `needle` (or the child died, or 15 s):
// returns the text from the needle to the end of its line, or "".
std::string wait_for(const std::filesystem::path& path, const std::string& needle,
                     const Child* child = nullptr);
bool wait_for_file(const std::filesystem::path& path, const Child* child = nullptr);

// A fresh folder under the build tree for one test.
std::filesystem::path scratch(const std::string& name);
void write_text(const std::filesystem::path& path, const std::string& text);

// One column "value", row i holds i * 0.25 (exact in binary).
void write_ramp_csv(const std::filesystem::path& path, std::size_t samples);

struct Row {
  std::uint64_t index;
  double value;
};
std::vector<Row> read_sink_csv(const std::filesystem::path& path);

}  // namespace nettest
