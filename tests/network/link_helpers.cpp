#include "link_helpers.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>

namespace nettest {

Child run_graph(const std::filesystem::path& graph, const std::filesystem::path& out,
                const std::filesystem::path& log) {
  return spawn_cli({"run", graph.string(), "--out", out.string()}, log);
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

std::string capture_graph_text(const std::filesystem::path& input, const std::string& extra_params,
                               const std::string& endpoint, const std::string& binding) {
  return "name: \"capture\"\n"
         "node { name: \"source\" plugin: \"file_source\" output_stream: \"raw\"\n"
         "  param { key: \"path\" value: \"" +
         input.string() +
         "\" }\n"
         "  param { key: \"skip_lines\" value: \"1\" }\n" +
         extra_params + "}\nnetwork { stream: \"raw\" endpoint: \"" + endpoint + "\" " + binding +
         " }\n";
}

std::string paced(int rate_hz, int batch) {
  return "  param { key: \"sample_rate_hz\" value: \"" + std::to_string(rate_hz) +
         "\" }\n  param { key: \"batch_size\" value: \"" + std::to_string(batch) +
         "\" }\n  param { key: \"realtime\" value: \"true\" }\n";
}

Child start_capture(const std::filesystem::path& dir, std::size_t samples,
                    const std::string& extra_params, const std::string& binding,
                    const std::string& endpoint) {
  write_ramp_csv(dir / "in.csv", samples);
  write_text(dir / "capture.pbtxt",
             capture_graph_text(dir / "in.csv", extra_params, endpoint, binding));
  return run_graph(dir / "capture.pbtxt", dir / "cap_out", dir / "capture.log");
}

::testing::AssertionResult stream_to_end(const std::filesystem::path& dir, std::size_t samples,
                                         const std::string& extra_params,
                                         const std::string& binding) {
  Child sender = start_capture(dir, samples, extra_params, binding);
  const std::string endpoint = bound_endpoint(sender);
  if (endpoint.empty()) {
    return ::testing::AssertionFailure() << "no bound endpoint\n" << read_text(sender.log);
  }
  write_text(dir / "process.pbtxt", process_graph_text(endpoint, "insecure: true"));
  Child receiver = run_graph(dir / "process.pbtxt", dir / "run", dir / "process.log");
  if (const int code = wait_exit(receiver); code != 0) {
    return ::testing::AssertionFailure() << "receiver exit " << code << "\n"
                                         << read_text(receiver.log);
  }
  if (const int code = wait_exit(sender); code != 0) {
    return ::testing::AssertionFailure() << "sender exit " << code << "\n" << read_text(sender.log);
  }
  return ::testing::AssertionSuccess();
}

std::string process_graph_text(const std::string& endpoint, const std::string& binding) {
  return "name: \"process\"\n"
         "node { name: \"sink\" plugin: \"csv_sink\" input_stream: \"raw\"\n"
         "  param { key: \"report_file\" value: \"out.csv\" } }\n"
         "network { stream: \"raw\" endpoint: \"" +
         endpoint + "\" " + binding + " }\n";
}

std::string bound_endpoint(const Child& sender) {
  const std::string line = wait_for(sender.log, "bound at ", &sender);
  return line.empty() ? "" : line.substr(std::string("bound at ").size());
}

std::uint16_t port_of(const std::string& endpoint) {
  const auto colon = endpoint.rfind(':');
  if (colon == std::string::npos) return 0;
  return static_cast<std::uint16_t>(std::stoul(endpoint.substr(colon + 1)));
}

std::vector<Range> reported_gaps(const std::string& log) {
  std::vector<Range> out;
  const std::regex gap("gap: producer '[^']*' lost samples \\[([0-9]+), ([0-9]+)\\)");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), gap); it != std::sregex_iterator();
       ++it) {
    out.push_back({std::stoull((*it)[1]), std::stoull((*it)[2])});
  }
  return out;
}

std::vector<Range> missing_ranges(const std::vector<Row>& rows, std::uint64_t total) {
  std::vector<Range> out;
  std::uint64_t next = 0;
  for (const auto& r : rows) {
    if (r.index > next) out.push_back({next, r.index});
    next = r.index + 1;
  }
  if (next < total) out.push_back({next, total});
  return out;
}

namespace {

nlohmann::json first_stream(const std::string& json) {
  const auto parsed = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (parsed.is_discarded() || !parsed.contains("network") || parsed["network"].empty()) return {};
  return parsed["network"][0];
}

}  // namespace

std::uint64_t json_field(const std::string& json, const std::string& key) {
  const auto stream = first_stream(json);
  if (!stream.is_object() || !stream.contains(key) || !stream[key].is_number_unsigned()) {
    return UINT64_MAX;
  }
  return stream[key].get<std::uint64_t>();
}

std::vector<Range> json_gap_ranges(const std::string& json) {
  std::vector<Range> out;
  const auto stream = first_stream(json);
  if (!stream.is_object() || !stream.contains("gap_ranges")) return out;
  for (const auto& g : stream["gap_ranges"]) {
    out.push_back({g.at("first").get<std::uint64_t>(), g.at("end").get<std::uint64_t>()});
  }
  return out;
}

void expect_ramp(const std::vector<Row>& rows, std::uint64_t first, std::uint64_t end) {
  ASSERT_EQ(rows.size(), end - first);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::uint64_t want = first + i;
    if (rows[i].index != want || rows[i].value != static_cast<double>(want) * 0.25) {
      FAIL() << "row " << i << ": index " << rows[i].index << " value " << rows[i].value
             << ", expected index " << want << " value " << want * 0.25;
    }
  }
}

}  // namespace nettest
