// driftflow report DIR: the tables of a finished run, read back from the
// result files its sinks wrote (centering.json, identify.json, kalman.json,
// allan.json), after checking them against the run's manifest (run.json):
// a folder whose files are not all those one run published is refused. Prints what it finds;
// computes nothing of its own beyond ratios. Published values to compare with are whatever the
// files carry as "study_reference" (set by the graph): the framework knows no study.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "cli/graph_session.hpp"
#include "cli/verb.hpp"
#include "results/run_manifest.hpp"

namespace driftflow::cli {
namespace {

using nlohmann::json;

std::optional<json> load(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    std::cerr << "warning: " << file.string() << ": not valid JSON: " << e.what() << '\n';
    return std::nullopt;
  }
}

// A number, or the first element of a list of numbers (per-channel values).
double number(const json& j, const char* key, double fallback = std::nan("")) {
  if (!j.is_object() || !j.contains(key)) return fallback;
  const json& v = j[key];
  if (v.is_number()) return v.get<double>();
  if (v.is_array() && !v.empty() && v[0].is_number()) return v[0].get<double>();
  return fallback;
}

void print_centering(const json& c) {
  std::printf("samples          %.0f at %g Hz (%.1f s)\n", number(c, "samples"),
              number(c, "sample_rate_hz"), number(c, "samples") / number(c, "sample_rate_hz"));
  const double m = c.contains("mean") ? number(c, "mean") : number(c, "average_removed");
  std::printf("removed mean     %.6g %s (centering mode %s)\n", m,
              c.value("unit", std::string()).c_str(), c.value("mode", std::string()).c_str());
}

// "; study: VALUE" from a result's study_reference, "" when it has none.
std::string study_note(const json& result) {
  const double value = number(result.value("study_reference", json::object()), "value");
  if (std::isnan(value)) return "";
  char text[64];
  std::snprintf(text, sizeof text, "; study: %g", value);
  return text;
}

void print_identify(const json& id) {
  std::printf("\nADF test (augmented Dickey-Fuller, MacKinnon p-values)\n");
  std::printf("  %-5s %11s %9s %5s %6s %9s %9s %9s\n", "form", "statistic", "p-value", "lag",
              "nobs", "1%", "5%", "10%");
  for (const auto& a : id.value("adf", json::array())) {
    const json crit = a.value("critical", json::object());
    std::printf("  %-5s %11.4f %9.4g %5d %6d %9.4f %9.4f %9.4f\n",
                a.value("regression", std::string()).c_str(), number(a, "statistic"),
                number(a, "pvalue"), a.value("usedlag", 0), a.value("nobs", 0), number(crit, "1%"),
                number(crit, "5%"), number(crit, "10%"));
  }
  auto candidates = id.value("candidates", json::array());
  std::sort(candidates.begin(), candidates.end(),
            [](const json& a, const json& b) { return number(a, "aic") < number(b, "aic"); });
  std::printf("\nARMA(p,q) candidates by AIC (exact Gaussian likelihood; best 8 of %zu)\n",
              candidates.size());
  std::printf("  %-3s %-3s %-5s %13s %13s %13s %s\n", "p", "q", "trend", "llf", "aic", "bic",
              "converged");
  for (std::size_t i = 0; i < candidates.size() && i < 8; ++i) {
    const auto& c = candidates[i];
    std::printf("  %-3d %-3d %-5s %13.2f %13.2f %13.2f %s\n", c.value("p", 0), c.value("q", 0),
                c.value("trend", std::string()).c_str(), number(c, "llf"), number(c, "aic"),
                number(c, "bic"), c.value("converged", false) ? "yes" : "NO");
  }
  const json best = id.value("best", json::object());
  std::printf("chosen           ARMA(%d,%d) trend %s (AIC %.2f)\n", best.value("p", 0),
              best.value("q", 0), best.value("trend", std::string()).c_str(), number(best, "aic"));
  std::printf("AR(1) LS coef.   %.4f  (sum a_i a_i+1 / sum a_i^2%s)\n", number(id, "ar1_ls"),
              study_note(id).c_str());
}

void print_kalman(const json& k) {
  std::printf("\nKalman filter    phi %.4g, q %.4g, r %.4g (%s gain, %s covariance)\n",
              number(k, "phi"), number(k, "q"), number(k, "r"),
              k.value("gain", std::string()).c_str(), k.value("covariance", std::string()).c_str());
}

void print_allan(const json& a) {
  std::printf("\nAllan deviation (overlapping)  bias instability = minimum of the curve\n");
  std::printf("  %-10s %12s %10s %9s %14s\n", "stream", "min adev", "mg", "tau [s]", "VRW");
  std::map<std::string, double> mg, study_mg;
  for (const auto& s : a.value("streams", json::array())) {
    const json bias = s.value("bias_instability", json::object());
    const json vrw = s.value("velocity_random_walk", json::object());
    const std::string label = s.value("label", std::string());
    mg[label] = number(bias, "mg");
    const json reference = s.value("study_reference", json::object());
    if (reference.value("unit", std::string()) == "mg")
      study_mg[label] = number(reference, "value");
    // No mg without a unit of acceleration: "-", not nan.
    char mg_text[32] = "-";
    if (std::isfinite(mg[label])) std::snprintf(mg_text, sizeof mg_text, "%.4f", mg[label]);
    std::printf("  %-10s %12.4g %10s %9.3g %14.4g %s\n", label.c_str(), number(bias, "adev"),
                mg_text, number(bias, "tau"), number(vrw, "value"),
                vrw.value("unit", std::string()).c_str());
  }
  if (mg.count("raw") && mg.count("filtered") && mg["filtered"] > 0) {
    std::printf("  ratio raw/filtered %.1f", mg["raw"] / mg["filtered"]);
    if (study_mg.count("raw") && study_mg.count("filtered") && study_mg["filtered"] > 0) {
      std::printf("   (study: %g mg -> %g mg, ratio %.1f)", study_mg["raw"], study_mg["filtered"],
                  study_mg["raw"] / study_mg["filtered"]);
    }
    std::printf("\n");
  }
}

void print_run(const results::RunManifest& m) {
  std::printf("run              %s of graph '%s', %s to %s: %s\n", m.id.c_str(), m.graph.c_str(),
              m.started_utc.c_str(), m.ended_utc.c_str(), m.status.c_str());
  for (const auto& why : m.partial) std::printf("  PARTIAL: %s\n", why.c_str());
  if (!m.error.empty()) std::printf("  FAILED: %s\n", m.error.c_str());
  const json& p = m.provenance;
  if (p.contains("driftflow")) {
    const json& d = p["driftflow"];
    std::printf("made by          driftflow %s (%s, %s %s) on %s\n",
                d.value("version", std::string()).c_str(),
                d.value("source_revision", std::string()).c_str(),
                d.value("compiler", std::string()).c_str(),
                d.value("build_type", std::string()).c_str(),
                p.value("host", std::string()).c_str());
  }
  // A file read (size and hash), one the run could not read, a device, or
  // none at all (the graph a verb such as allan builds in memory).
  auto identity = [](const char* label, const json& f) {
    const std::string path = f.value("path", std::string());
    if (f.contains("bytes")) {
      std::printf("%-16s %s (%llu bytes, sha256 %.16s...)\n", label, path.c_str(),
                  static_cast<unsigned long long>(f.value("bytes", 0ull)),
                  f.value("sha256", std::string("-")).c_str());
    } else if (f.contains("error")) {
      std::printf("%-16s %s (not read: %s)\n", label, path.c_str(),
                  f.value("error", std::string()).c_str());
    } else if (f.contains("kind")) {
      std::printf("%-16s %s (%s)\n", label, path.c_str(), f.value("kind", std::string()).c_str());
    } else {
      std::printf("%-16s %s (no file)\n", label, path.c_str());
    }
  };
  if (p.contains("graph")) identity("graph file", p["graph"]);
  for (const auto& input : p.value("inputs", json::array())) identity("input", input);
}

int report_verb(const std::vector<std::string>& args) {
  namespace po = boost::program_options;
  std::string dir;
  po::options_description description("report options");
  description.add_options()("dir", po::value(&dir)->required(), "output folder of a run");
  po::positional_options_description positional;
  positional.add("dir", 1);
  po::variables_map vm;
  if (auto code = parse_verb_args(args, "driftflow report DIR", description, positional, vm)) {
    return *code;
  }
  const std::filesystem::path root(dir);
  if (!std::filesystem::is_directory(root)) {
    std::cerr << "driftflow report: " << dir << ": no such folder\n";
    return kExitUsage;
  }
  std::optional<results::RunManifest> manifest;
  try {
    manifest = results::read_manifest(root);
  } catch (const std::exception& e) {
    std::cerr << "driftflow report: " << e.what() << '\n';
    return kExitFailure;
  }
  if (!manifest) {
    bool has_results = false;
    for (const auto& entry : std::filesystem::directory_iterator(root)) {
      has_results |= entry.is_regular_file() && entry.path().filename().string()[0] != '.';
    }
    std::cerr << "driftflow report: " << dir << ": "
              << (has_results ? "result files but no run.json, so nothing says they come from "
                                "one run (its publishing was cut short, or driftflow run did not "
                                "write them); run the graph again"
                              : "no run.json: not the output folder of a driftflow run")
              << '\n';
    // A folder of no run is a wrong argument (as for verify); results
    // without their run.json, a run that did not finish publishing.
    return has_results ? kExitFailure : kExitUsage;
  }
  const auto mismatches = results::manifest_mismatches(root, *manifest);
  if (!mismatches.empty()) {
    for (const auto& line : mismatches) std::cerr << "driftflow report: " << line << '\n';
    std::cerr << "driftflow report: " << dir << " no longer holds what run " << manifest->id
              << " published (the folder mixes runs); run the graph again\n";
    return kExitFailure;
  }
  print_run(*manifest);
  std::set<std::string> listed;
  for (const auto& f : manifest->files) listed.insert(f.path);
  // Only files the manifest lists are shown: anything else in the folder
  // is not known to belong to this run.
  auto from_run = [&](const std::string& name) -> std::optional<json> {
    if (!listed.count(name)) {
      if (std::filesystem::exists(root / name)) {
        std::cerr << "note: " << (root / name).string() << " is not from run " << manifest->id
                  << " (run.json does not list it); not shown\n";
      }
      return std::nullopt;
    }
    return load(root / name);
  };
  bool any = false;
  if (auto c = from_run("centering.json")) print_centering(*c), any = true;
  if (auto id = from_run("identify.json")) print_identify(*id), any = true;
  if (auto k = from_run("kalman.json")) print_kalman(*k), any = true;
  if (auto a = from_run("allan.json")) print_allan(*a), any = true;
  if (!any) {
    std::cerr << "driftflow report: " << dir << ": run " << manifest->id
              << " has no result files report reads (centering.json, identify.json, "
              << "kalman.json, allan.json)\n";
    return kExitFailure;
  }
  return kExitOk;
}

const RegisterVerb registered{
    {"report", "print the tables of a finished run from its result files", report_verb}};

}  // namespace
}  // namespace driftflow::cli
