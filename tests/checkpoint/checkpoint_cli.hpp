#pragma once
// What the checkpoint tests share: the graphs they kill and resume, a
// record long enough to be killed in the middle of, and the comparison of
// a resumed run's results with an uninterrupted run's.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace driftflow::checkpoint_test {

// A static-drift record: AR(1) drift (phi 0.95) plus white noise around
// -9.80665 m/s^2, from a fixed seed; one value a line.
void write_record(const std::filesystem::path& path, std::size_t samples);

// record -> running centering -> ar_kalman (phi, q, r given) -> filtered.csv,
// and allan_sink on the centered and filtered streams: every result is
// written as the stream flows, so a kill lands in the middle of them.
std::string streaming_graph(const std::filesystem::path& record);

// Whether every plugin of `names` was built in this tree (the
// ThreadSanitizer tree builds a few); a test that needs one skips otherwise.
bool plugins_built(const std::vector<std::string>& names);
// The plugins of streaming_graph().
inline const std::vector<std::string> kStreamingPlugins{"file_source", "centering", "ar_kalman",
                                                        "allan_sink", "csv_sink"};

// The files a run published in OUT, without run.json and with each JSON
// result's "run" block (its run id differs from run to run) removed.
std::map<std::string, std::string> published_results(const std::filesystem::path& out);

}  // namespace driftflow::checkpoint_test
