// Files a graph writes (docs/reliability.md, classes "half-published
// results" and "keys and files"): two sinks that would write one file, and
// a sink that would write the record the graph replays, are refused before
// anything runs, with both nodes and the file named.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

namespace fs = std::filesystem;

std::string source(const fs::path& record) {
  return R"(node { name: "source" plugin: "file_source" output_stream: "raw"
  param { key: "path" value: ")" +
         record.string() + R"(" } }
)";
}

TEST(FileUseCli, TwoSinksWritingOneFileAreRefused) {
  const testing::ScratchDir dir("rel_files_twice");
  testing::write_text(dir / "x.csv", "1\n2\n3\n");
  const std::string graph =
      "name: \"twice\"\n" + source(dir / "x.csv") +
      R"(node { name: "a" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "r.csv" } }
node { name: "b" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "./r.csv" } }
)";
  const auto r = run_graph_text(dir, graph);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r, "g.pbtxt:5:1: node 'b': parameter 'report_file' writes " +
                         fs::weakly_canonical(dir / "out" / "r.csv").string() +
                         ", which node 'a' (parameter 'report_file') writes too: give one of "
                         "them another file name"))
      << r.out;
  EXPECT_FALSE(fs::exists(dir / "out")) << "nothing ran";
}

TEST(FileUseCli, TwoNodesWithTheSameDefaultReportAreRefused) {
  if (!plugin_built("centering")) GTEST_SKIP() << "centering not built in this tree";
  const testing::ScratchDir dir("rel_files_default");
  testing::write_text(dir / "x.csv", "1\n2\n3\n");
  const std::string graph =
      "name: \"defaults\"\n" + source(dir / "x.csv") +
      R"(node { name: "c1" plugin: "centering" input_stream: "in:raw" output_stream: "out:a" }
node { name: "c2" plugin: "centering" input_stream: "in:a" output_stream: "out:b" }
node { name: "sink" plugin: "null_sink" input_stream: "b" }
)";
  testing::write_text(dir / "g.pbtxt", graph);
  const auto r = cli_with_test_plugins({"validate", (dir / "g.pbtxt").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r, "node 'c2': parameter 'report_file' writes ")) << r.out;
  EXPECT_TRUE(has(r, "centering.json, which node 'c1' (parameter 'report_file') writes too"))
      << r.out;
}

// The files a node writes that no parameter names as given: allan_sink's
// curves beside its report, csv_sink's <node>.csv, null_sink's
// <node>_latency.json. Before, validation passed and one file replaced the
// other (exit 0), or the run failed at publishing after all its work.
TEST(FileUseCli, FilesNoParameterNamesAreCheckedToo) {
  if (!plugin_built("allan_sink")) GTEST_SKIP() << "allan_sink not built in this tree";
  const testing::ScratchDir dir("rel_files_implied");
  testing::write_text(dir / "x.csv", "1\n2\n3\n");
  const std::string graph = "name: \"implied\"\n" + source(dir / "x.csv") +
                            R"(node { name: "allan" plugin: "allan_sink" input_stream: "in:raw" }
node { name: "curves" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "allan.csv" } }
node { name: "s1" plugin: "csv_sink" input_stream: "raw" }
node { name: "s2" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "s1.csv" } }
node { name: "k" plugin: "null_sink" input_stream: "raw" param { key: "latency" value: "true" } }
node { name: "k2" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "k_latency.json" } }
node { name: "other" plugin: "allan_sink" input_stream: "in:raw" param { key: "report_file" value: "allan.JSON" } }
)";
  const auto r = run_graph_text(dir, graph);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const std::string out = fs::weakly_canonical(dir / "out").string();
  EXPECT_TRUE(has(r, "g.pbtxt:5:1: node 'curves': parameter 'report_file' writes " + out +
                         "/allan.csv, which node 'allan' (the curves beside report_file) "
                         "writes too: give one of them another file name"))
      << r.out;
  EXPECT_TRUE(has(r, "g.pbtxt:7:1: node 's2': parameter 'report_file' writes " + out +
                         "/s1.csv, which node 's1' (its default report_file, <node name>.csv) "
                         "writes too"))
      << r.out;
  EXPECT_TRUE(has(r, "g.pbtxt:9:1: node 'k2': parameter 'report_file' writes " + out +
                         "/k_latency.json, which node 'k' (latency: true, its <node "
                         "name>_latency.json) writes too"))
      << r.out;
  EXPECT_TRUE(has(r, "g.pbtxt:10:1: node 'other' writes " + out +
                         "/allan.csv (the curves beside report_file), which node 'allan' (the "
                         "curves beside report_file) writes too"))
      << r.out;
  EXPECT_FALSE(fs::exists(dir / "out")) << "nothing ran";
}

TEST(FileUseCli, AFolderAsAResultFileIsRefused) {
  const testing::ScratchDir dir("rel_files_folder");
  testing::write_text(dir / "x.csv", "1\n2\n3\n");
  for (const std::string name : {".", "..", "sub/", "/tmp/"}) {
    const std::string graph =
        "name: \"folder\"\n" + source(dir / "x.csv") +
        R"(node { name: "sink" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: ")" +
        name + R"(" } }
)";
    const auto r = run_graph_text(dir, graph);
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.out;
    EXPECT_TRUE(has(r, "g.pbtxt:4:1: node 'sink': parameter 'report_file' (" + name +
                           ") names a folder, not a file: give a file name"))
        << r.out;
  }
  EXPECT_FALSE(fs::exists(dir / "out")) << "nothing ran";
}

TEST(FileUseCli, ASinkWritingTheRecordTheGraphReadsIsRefused) {
  const testing::ScratchDir dir("rel_files_input");
  fs::create_directories(dir / "out");
  testing::write_text(dir / "out" / "x.csv", "1\n2\n3\n");
  const std::string graph =
      "name: \"overwrite\"\n" + source(dir / "out" / "x.csv") +
      R"(node { name: "sink" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "x.csv" } }
)";
  const auto r = run_graph_text(dir, graph);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r, "node 'sink': parameter 'report_file' would write " +
                         fs::weakly_canonical(dir / "out" / "x.csv").string() +
                         ", the file node 'source' reads (parameter 'path'): the record would be "
                         "replaced by a result"))
      << r.out;
  EXPECT_EQ(testing::read_text(dir / "out" / "x.csv"), "1\n2\n3\n") << "the record is intact";
}

}  // namespace
}  // namespace driftflow::reliability
