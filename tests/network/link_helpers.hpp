#pragma once
// Helpers shared by the link tests (proxy cuts, network namespaces): graph
// text for a capture and a processing graph, the sender's bound endpoint,
// and children that are always killed, even when an assertion fails.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "process.hpp"

namespace nettest {

// file_source (the ramp in `input`, plus `extra_params`) -> stream "raw"
// bound at `endpoint` with the binding fields `binding`.
std::string capture_graph_text(const std::filesystem::path& input, const std::string& extra_params,
                               const std::string& endpoint, const std::string& binding);
// stream "raw" from `endpoint` -> csv_sink out.csv.
std::string process_graph_text(const std::string& endpoint, const std::string& binding);

// "tcp://HOST:PORT" from the sender's "bound at" log line, or "".
std::string bound_endpoint(const Child& sender);
std::uint16_t port_of(const std::string& endpoint);

// Exit code, or -1 after `seconds` (the child is then killed).
int wait_exit_within(Child& child, int seconds);

// Kills (SIGKILL) and reaps every registered child that still runs when
// the test leaves its scope, whichever way it leaves.
class Reaper {
 public:
  Reaper() = default;
  Reaper(const Reaper&) = delete;
  Reaper& operator=(const Reaper&) = delete;
  ~Reaper();
  Child& add(Child child);

 private:
  std::vector<std::unique_ptr<Child>> children_;
};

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
