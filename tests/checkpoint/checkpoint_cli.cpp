#include "checkpoint_cli.hpp"

#include <cstdio>
#include <fstream>
#include <random>

namespace driftflow::checkpoint_test {
namespace fs = std::filesystem;

void write_record(const fs::path& path, std::size_t samples) {
  std::mt19937_64 rng(20261223);
  std::normal_distribution<double> white(0.0, 2e-3), drive(0.0, 1e-3);
  std::ofstream out(path);
  double drift = 0;
  char line[40];
  for (std::size_t i = 0; i < samples; ++i) {
    drift = 0.95 * drift + drive(rng);
    std::snprintf(line, sizeof line, "%.17g\n", -9.80665 + drift + white(rng));
    out << line;
  }
}

std::string streaming_graph(const fs::path& record) {
  return R"(name: "ckpt_stream"
node { name: "source" plugin: "file_source" output_stream: "accel"
  param { key: "path" value: ")" +
         record.string() + R"(" }
  param { key: "sample_rate_hz" value: "100" } param { key: "unit" value: "m/s^2" }
  param { key: "batch_size" value: "500" } }
node { name: "center" plugin: "centering" input_stream: "accel" output_stream: "centered"
  param { key: "mode" value: "running" } param { key: "time_constant_s" value: "30" } }
node { name: "kalman" plugin: "ar_kalman" input_stream: "in:centered" output_stream: "out:filtered"
  param { key: "phi" value: "0.95" } param { key: "q" value: "1e-6" } param { key: "r" value: "4e-6" } }
node { name: "allan" plugin: "allan_sink" input_stream: "raw:centered" input_stream: "filtered:filtered"
  param { key: "tau" value: "octave" } }
node { name: "csv" plugin: "csv_sink" input_stream: "filtered" param { key: "report_file" value: "filtered.csv" } }
)";
}

bool plugins_built(const std::vector<std::string>& names) {
  for (const auto& name : names) {
    if (!fs::exists(std::string(DRIFTFLOW_PLUGIN_DIR) + "/" + name + ".so")) return false;
  }
  return true;
}

std::map<std::string, std::string> published_results(const fs::path& out) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || name == "run.json" || name.front() == '.') continue;
    std::string text = testing::read_text(entry.path());
    if (entry.path().extension() == ".json") {
      auto json = nlohmann::json::parse(text);
      json.erase("run");
      text = json.dump(1);
    }
    files[name] = std::move(text);
  }
  return files;
}

}  // namespace driftflow::checkpoint_test
