#pragma once
// Helpers shared by the network tests: graph text for a capture and a
// processing graph, starting them, the sender's bound endpoint, the input
// ramp, and what the receiver reports lost.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "files.hpp"
#include "process.hpp"
#include "scratch_dir.hpp"

namespace nettest {

using namespace driftflow::testing;

// Length of the long streams: ThreadSanitizer runs these graphs some 50
// times slower, and the races it looks for do not need the volume.
constexpr std::uint64_t stream_samples(std::uint64_t normal) {
#if defined(__SANITIZE_THREAD__)
  return normal / 10;
#else
  return normal;
#endif
}

// `driftflow run GRAPH --out OUT`, stdout and stderr to LOG.
Child run_graph(const std::filesystem::path& graph, const std::filesystem::path& out,
                const std::filesystem::path& log);

// One column "value", row i holds i * 0.25 (exact in binary).
void write_ramp_csv(const std::filesystem::path& path, std::size_t samples);

using Row = SinkSample;
// A gtest failure unless `rows` are the ramp's samples [first, end): index
// i, value i * 0.25.
void expect_ramp(const std::vector<Row>& rows, std::uint64_t first, std::uint64_t end);

// file_source (the ramp in `input`, plus `extra_params`) -> stream "raw"
// bound at `endpoint` with the binding fields `binding`.
std::string capture_graph_text(const std::filesystem::path& input, const std::string& extra_params,
                               const std::string& endpoint, const std::string& binding);
// file_source parameters (for capture_graph_text) that send the ramp at
// `rate_hz` in real time, `batch` samples a message.
std::string paced(int rate_hz, int batch);

// The ramp of `samples` rows in DIR/in.csv sent by a capture graph
// (DIR/capture.pbtxt: capture_graph_text with `extra_params` and
// `binding`) that binds `endpoint`; its output in DIR/cap_out, its log in
// DIR/capture.log.
Child start_capture(const std::filesystem::path& dir, std::size_t samples,
                    const std::string& extra_params, const std::string& binding,
                    const std::string& endpoint = "tcp://127.0.0.1:*");
// The ramp streamed from start to end: start_capture(dir, samples,
// extra_params, binding), then an insecure processing graph
// (DIR/process.pbtxt, output in DIR/run, log in DIR/process.log) until
// both exit; a failure says which side and holds its log.
::testing::AssertionResult stream_to_end(const std::filesystem::path& dir, std::size_t samples,
                                         const std::string& extra_params,
                                         const std::string& binding);
// stream "raw" from `endpoint` -> csv_sink out.csv.
std::string process_graph_text(const std::string& endpoint, const std::string& binding);

// "tcp://HOST:PORT" from the sender's "bound at" log line, or "".
std::string bound_endpoint(const Child& sender);
std::uint16_t port_of(const std::string& endpoint);

// Gap ranges [first, end) from the receiver's "gap: ... lost samples [a, b)" lines.
struct Range {
  std::uint64_t first, end;
  bool operator==(const Range&) const = default;
};
std::vector<Range> reported_gaps(const std::string& log);
// Missing index ranges of [0, total) in rows whose indices strictly rise.
std::vector<Range> missing_ranges(const std::vector<Row>& rows, std::uint64_t total);

// From network.json (one stream): a counter of its entry, or UINT64_MAX
// when the file does not parse or has no such counter; its gap ranges.
std::uint64_t json_field(const std::string& json, const std::string& key);
std::vector<Range> json_gap_ranges(const std::string& json);

}  // namespace nettest
