// The CSV that csv_sink writes, read back as pandas would: the index column
// must type as int64 (digits only, also past 10^5), and every value must
// parse to the very double that went in (-0, 1e-300, 1/3, 1e308).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string f; std::getline(in, f, ',');) fields.push_back(f);
  return fields;
}

class CsvSinkFormat : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("csv_sink_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs file_source(input) -> csv_sink and returns the exit code.
  // `label` as written in the graph file (pbtxt escapes).
  int run(const fs::path& input, const std::string& sink_params, const std::string& label = "x") {
    const auto graph = dir_ / "g.pbtxt";
    std::ofstream(graph) << "name: \"csv\"\n"
                         << "node { name: \"src\" plugin: \"file_source\" output_stream: \"x\"\n"
                         << "  param { key: \"path\" value: \"" << input.string() << "\" }\n"
                         << "  param { key: \"label\" value: \"" << label << "\" } }\n"
                         << "node { name: \"sink\" plugin: \"csv_sink\" input_stream: \"x\"\n"
                         << "  param { key: \"report_file\" value: \"out.csv\" }" << sink_params
                         << " }\n";
    const std::string cmd = std::string(DRIFTFLOW_CLI) + " run " + graph.string() + " --out " +
                            (dir_ / "out").string() + " >" + (dir_ / "log.txt").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  fs::path dir_;
};

TEST_F(CsvSinkFormat, IndexIsAnIntegerAndValuesReadBackBitForBit) {
  // Values whose text form is easy to get wrong, placed past index 10^5,
  // where a double-formatted index would turn into 1e+05.
  const std::vector<double> special = {0.1, 1e-300, -0.0, 1.0 / 3.0, 1e308, -2.5e-7};
  constexpr std::size_t kLead = 100000;
  const auto input = dir_ / "in.csv";
  {
    std::ofstream f(input);
    for (std::size_t i = 0; i < kLead; ++i) f << (i % 7) << '\n';
    for (double v : special) {
      char text[32];
      const auto r = std::to_chars(text, text + sizeof text, v);
      f << std::string(text, r.ptr) << '\n';
    }
  }
  ASSERT_EQ(run(input, ""), 0) << std::ifstream(dir_ / "log.txt").rdbuf();

  std::ifstream in(dir_ / "out" / "out.csv");
  ASSERT_TRUE(in) << "no out.csv";
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "index,time_s,x");  // the header is unchanged
  std::size_t row = 0;
  std::vector<std::string> tail_text;
  while (std::getline(in, line)) {
    const auto fields = split(line);
    ASSERT_EQ(fields.size(), 3u) << "row " << row << ": " << line;
    // pandas types a column int64 only when every cell is digits.
    const std::string& index = fields[0];
    ASSERT_EQ(index.find_first_not_of("0123456789"), std::string::npos)
        << "row " << row << ": index '" << index << "'";
    std::int64_t parsed = -1;
    const auto r = std::from_chars(index.data(), index.data() + index.size(), parsed);
    ASSERT_EQ(r.ptr, index.data() + index.size());
    ASSERT_EQ(parsed, static_cast<std::int64_t>(row));
    // strtod, as pandas' round-trip float parser: the exact bits.
    const double expected = row < kLead ? static_cast<double>(row % 7) : special[row - kLead];
    const double value = std::strtod(fields[2].c_str(), nullptr);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(value), std::bit_cast<std::uint64_t>(expected))
        << "row " << row << ": '" << fields[2] << "'";
    if (row >= kLead) tail_text.push_back(fields[2]);
    ++row;
  }
  EXPECT_EQ(row, kLead + special.size());
  ASSERT_EQ(tail_text.size(), special.size());
  EXPECT_EQ(tail_text[2], "-0");      // the sign of zero survives
  EXPECT_EQ(tail_text[1], "1e-300");  // shortest form, not 1.0000000000000001e-300
}

TEST_F(CsvSinkFormat, ValuesOnlyWithoutHeader) {
  const auto input = dir_ / "in.csv";
  std::ofstream(input) << "1.5\n-0\n";
  ASSERT_EQ(run(input,
                " param { key: \"header\" value: \"false\" }"
                " param { key: \"index_and_time\" value: \"false\" }"),
            0)
      << std::ifstream(dir_ / "log.txt").rdbuf();
  std::ifstream in(dir_ / "out" / "out.csv");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "1.5\n-0\n");
}

// A label with a comma, a quote or a line break is one header field, quoted
// as RFC 4180 asks (quotes doubled), so a CSV reader still sees 3 columns.
TEST_F(CsvSinkFormat, AHeaderLabelWithCommaQuoteOrLineBreakIsQuoted) {
  const auto input = dir_ / "in.csv";
  std::ofstream(input) << "1.5\n";
  ASSERT_EQ(run(input, "", "accel, \\\"z\\\"\\nm/s^2"), 0)
      << std::ifstream(dir_ / "log.txt").rdbuf();
  std::ifstream in(dir_ / "out" / "out.csv");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "index,time_s,\"accel, \"\"z\"\"\nm/s^2\"\n0,0,1.5\n");
}

}  // namespace
