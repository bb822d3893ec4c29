// The output folder fails: a full file system (a 64 KiB tmpfs when this
// process may mount one), a per-process file-size limit (EFBIG, the same
// write error without privileges), and an output "folder" that is a file.
// The sink stops the graph with exit code 1 naming the file, an earlier
// result survives untouched, and nothing half-written is published under
// the result's name.
#include <sys/mount.h>

#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

// 100000 samples: about 2.5 MB of csv_sink output, far beyond the limits.
std::string ramp_to_csv(const std::filesystem::path& dir) {
  std::string text;
  for (int i = 0; i < 100000; ++i) text += std::to_string(i) + "\n";
  testing::write_text(dir / "ramp.csv", text);
  return file_to_csv(dir / "ramp.csv");
}

// The sink stopped the graph naming the file it could not write, the
// earlier r.csv is untouched and no temporary file is left.
void expect_write_failed_and_earlier_result_kept(const testing::ProcessResult& r,
                                                 const std::filesystem::path& out) {
  EXPECT_EQ(r.exit_code, 1) << r.out;
  // The sink writes in the run's staging folder inside OUT (published only
  // when the run ends well).
  EXPECT_TRUE(has(r, "failed: node 'sink': cannot write " + (out / ".staging-").string())) << r.out;
  EXPECT_TRUE(has(r, "/r.csv.tmp (disk full?)")) << r.out;
  EXPECT_EQ(testing::read_text(out / "r.csv"), "earlier result\n");
  EXPECT_FALSE(std::filesystem::exists(out / "r.csv.tmp"));
}

TEST(OutputFaultCli, FullFileSystemStopsTheSinkAndKeepsTheEarlierResult) {
  const testing::ScratchDir dir("rel_disk_full");
  const auto out = dir / "out";
  std::filesystem::create_directories(out);
  if (::mount("tmpfs", out.c_str(), "tmpfs", 0, "size=64k") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs here (needs CAP_SYS_ADMIN); see "
                    "FileSizeLimitActsAsAFullDisk for the same fault without privileges";
  }
  testing::write_text(out / "r.csv", "earlier result\n");
  const auto r = run_graph_text(dir, ramp_to_csv(dir));
  expect_write_failed_and_earlier_result_kept(r, out);
  EXPECT_TRUE(std::filesystem::exists(out / "failed-run" / "r.csv.partial"));
  ::umount(out.c_str());
}

TEST(OutputFaultCli, FileSizeLimitActsAsAFullDisk) {
  const testing::ScratchDir dir("rel_fsize");
  const auto out = dir / "out";
  std::filesystem::create_directories(out);
  testing::write_text(out / "r.csv", "earlier result\n");
  testing::write_text(dir / "g.pbtxt", ramp_to_csv(dir));
  // SIGXFSZ ignored (kept across exec): writes past 32 KiB fail with EFBIG.
  const auto r = testing::run_process({"/bin/sh", "-c",
                                       "trap '' XFSZ; ulimit -f 64; exec \"$0\" run \"$1\" --out "
                                       "\"$2\"",
                                       DRIFTFLOW_CLI, (dir / "g.pbtxt").string(), out.string()});
  expect_write_failed_and_earlier_result_kept(r, out);
  // What was written before the fault is kept, marked as partial: a prefix
  // of the rows, each complete up to the limit.
  const std::string partial = testing::read_text(out / "failed-run" / "r.csv.partial");
  EXPECT_EQ(partial.size(), 32768u);
  EXPECT_EQ(partial.rfind("index,", 0), 0u) << partial.substr(0, 40);
}

TEST(OutputFaultCli, OutputFolderThatIsAFileIsNamed) {
  const testing::ScratchDir dir("rel_out_is_file");
  testing::write_text(dir / "out", "not a folder\n");
  const auto r = run_graph_text(dir, ramp_to_csv(dir));
  // Found before any node starts: a usage error, like a bad graph.
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r, "driftflow: output folder " + (dir / "out").string() +
                         ": cannot create it: Not a directory (give another with --out)"))
      << r.out;
  EXPECT_FALSE(has(r, "[source]")) << "no node may have run: " << r.out;
  EXPECT_EQ(testing::read_text(dir / "out"), "not a folder\n");
}

}  // namespace
}  // namespace driftflow::reliability
