// file_source: good, empty, header-only and malformed text; binary sizes.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "binary_reader.hpp"
#include "csv_reader.hpp"
#include "test_support.hpp"

namespace driftflow {
namespace {

using file_source::BinaryReader;
using file_source::CsvOptions;
using file_source::CsvReader;

std::vector<double> read_all(const std::string& text, CsvOptions options) {
  std::istringstream in(text);
  CsvReader reader(in, "t.csv", std::move(options));
  std::vector<double> values;
  while (reader.read(3, values) > 0) {
  }
  return values;
}

TEST(CsvReader, ReadsEachDelimiterAndLineEnding) {
  CsvOptions o;
  o.columns = {"2"};
  EXPECT_EQ(read_all("1,2.5\n2,3.5\n", o), (std::vector<double>{2.5, 3.5}));
  EXPECT_EQ(read_all("1;2.5;\r\n2;3.5;\r\n", o), (std::vector<double>{2.5, 3.5}));
  EXPECT_EQ(read_all("1\t2.5\n2\t3.5", o), (std::vector<double>{2.5, 3.5}));
  EXPECT_EQ(read_all("  1   2.5\n 2 3.5\n\n", o), (std::vector<double>{2.5, 3.5}));
}

TEST(CsvReader, SkipsHeadersAndSelectsColumnsByIndexOrName) {
  CsvOptions o;
  o.skip_lines = 2;
  o.header_line = 2;
  o.columns = {"y", "x"};
  EXPECT_EQ(read_all("# a comment\nt,x,y\n0,1,2\n1,3,4\n", o), (std::vector<double>{2, 1, 4, 3}));
  o.columns = {"z"};
  try {
    read_all("# a comment\nt,x,y\n0,1,2\n", o);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no column named 'z' in header line 2 (t, x, y)"),
              std::string::npos)
        << e.what();
  }
}

// A name the header holds twice is refused rather than read from its
// first column (the shared IMU records' second line names X, Y and Z once
// for each sensor).
TEST(CsvReader, ANameTheHeaderHoldsTwiceIsRefusedWithBothColumnNumbers) {
  CsvOptions o;
  o.skip_lines = 2;
  o.header_line = 2;
  // What reading `text` with `o` is refused with; "read" when it is not.
  const auto refusal = [&](const std::string& text) -> std::string {
    try {
      read_all(text, o);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "read";
  };
  const std::string imu = "Time;Orientation;;Acceleration;\n;X;Z;X;Z\n0;1;2;3;4\n";
  o.columns = {"Z"};
  EXPECT_EQ(refusal(imu),
            "t.csv: column name 'Z' is in header line 2 more than once (columns 3 and 5); "
            "give the column's number");
  o.columns = {"5"};
  EXPECT_EQ(read_all(imu, o), (std::vector<double>{4}));
  o.columns = {"X"};  // every column of the name is listed
  EXPECT_EQ(refusal("a\nX;X;Z;X\n1;2;3;4\n"),
            "t.csv: column name 'X' is in header line 2 more than once (columns 1, 2 and 4); "
            "give the column's number");
}

TEST(CsvReader, MalformedRowIsAnErrorWithFileAndLine) {
  CsvOptions o;
  o.columns = {"2"};
  try {
    read_all("1,2\n2,oops\n3,4\n", o);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "t.csv:2: field 2 'oops' is not a number");
  }
  try {
    read_all("1,2\n2\n", o);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "t.csv:2: expected at least 2 fields, got 1");
  }
  try {
    read_all("1,2\n2,nan\n", o);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "t.csv:2: field 2 is not finite (nan)");
  }
}

// A bad field as the message shows it: control bytes escaped (a NUL ended
// the message), at most 40 bytes of it, and a number beyond a double's
// range said to be that, not "not a number".
TEST(CsvReader, ABadFieldIsShownEscapedShortAndForWhatIsWrongWithIt) {
  auto message = [](const std::string& text) {
    try {
      read_all(text, CsvOptions{});
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(std::string("1\n2\0"
                                "3\n",
                                6)),
            "t.csv:2: field 1 '2\\x003' is not a number");
  EXPECT_EQ(message("1\n" + std::string(100000, '7') + "x\n"),
            "t.csv:2: field 1 '" + std::string(40, '7') + "... (100001 bytes)' is not a number");
  EXPECT_EQ(message("1\n1e400\n"), "t.csv:2: field 1 '1e400' is beyond the range of a double");
}

TEST(CsvReader, SkipModeCountsMalformedRows) {
  CsvOptions o;
  o.columns = {"2"};
  o.skip_malformed = true;
  std::istringstream in("1,2\n2,oops\n3,4\n4\n");
  CsvReader reader(in, "t.csv", o);
  std::vector<double> values;
  while (reader.read(10, values) > 0) {
  }
  EXPECT_EQ(values, (std::vector<double>{2, 4}));
  EXPECT_EQ(reader.malformed_rows(), 2u);
}

TEST(CsvReader, EmptyAndHeaderOnlyGiveNoSamples) {
  CsvOptions o;
  EXPECT_TRUE(read_all("", o).empty());
  o.skip_lines = 1;
  EXPECT_TRUE(read_all("time,value\n", o).empty());
}

TEST(BinaryReader, ReadsLittleEndianFloatsAndRefusesTornFiles) {
  const testing::ScratchDir dir("binary");
  const std::vector<float> samples{1.5f, -2.0f, 3.25f};
  {
    std::ofstream out(dir / "ok.f32", std::ios::binary);
    out.write(reinterpret_cast<const char*>(samples.data()), 12);
    std::ofstream torn(dir / "torn.f32", std::ios::binary);
    torn.write(reinterpret_cast<const char*>(samples.data()), 10);
  }
  BinaryReader reader((dir / "ok.f32").string(), file_source::SampleFormat::kFloat32, 1);
  std::vector<double> values;
  EXPECT_EQ(reader.read(100, values), 3u);
  EXPECT_EQ(values, (std::vector<double>{1.5, -2.0, 3.25}));
  try {
    BinaryReader torn((dir / "torn.f32").string(), file_source::SampleFormat::kFloat32, 1);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("10 bytes is not a whole number of f32 samples"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(BinaryReader((dir / "ok.f32").string(), file_source::SampleFormat::kFloat64, 1),
               std::runtime_error)
      << "12 bytes is not a whole number of f64 samples";
}

TEST(FileSource, EmptyFileIsAnErrorThroughTheGraph) {
  const testing::ScratchDir dir("empty");
  testing::write_text(dir / "empty.csv", "time,value\n");
  const auto result = testing::run_text(R"(
node { name: "source" plugin: "file_source" output_stream: "a"
       param { key: "path" value: ")" + (dir / "empty.csv").string() +
                                            R"(" } param { key: "skip_lines" value: "1" } }
node { name: "sink" plugin: "null_sink" input_stream: "a" })",
                                        dir);
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.error.find("node 'source': "), std::string::npos) << result.error;
  EXPECT_NE(result.error.find("no samples (empty file or header only)"), std::string::npos);
}

// A first line without numbers read as the column names is said in the
// log: it may have been a malformed sample ("N/A"), which skip_lines and
// header_line can say otherwise.
TEST(FileSource, AFirstLineReadAsTheColumnNamesIsSaid) {
  const testing::ScratchDir dir("guessed");
  testing::write_text(dir / "na.csv", "N/A\n1\n2\n");
  testing::write_text(dir / "g.pbtxt", R"(
node { name: "source" plugin: "file_source" output_stream: "a"
       param { key: "path" value: ")" + (dir / "na.csv").string() +
                                           R"(" } }
node { name: "sink" plugin: "null_sink" input_stream: "a" })");
  const auto result =
      testing::run_cli({"run", (dir / "g.pbtxt").string(), "--out", (dir / "out").string()});
  EXPECT_EQ(result.exit_code, 0) << result.out;
  EXPECT_NE(result.out.find("na.csv: 2 samples, line 1 read as the column names ('N/A')"),
            std::string::npos)
      << result.out;
}

// Columns that no record can have are refused by `validate`, with the
// node's line (before: validate said ok; the run failed with exit 1, or an
// empty list or entry silently read column 1 or the columns around it).
TEST(FileSource, ColumnsNoRecordHasAreRefusedAtValidation) {
  const testing::ScratchDir dir("columns");
  testing::write_text(dir / "in.csv", "a,b\n1,2\n");
  for (const auto& [columns, said] :
       {std::pair<std::string, std::string>{"0", "'0' is not a 1-based column number"},
        {"-1", "'-1' is not a 1-based column number"},
        {"1.5", "'1.5' is not a 1-based column number"},
        {"", "an empty entry"},
        {"1,,2", "an empty entry"}}) {
    testing::write_text(dir / "g.pbtxt", R"(
node { name: "source" plugin: "file_source" output_stream: "a"
       param { key: "path" value: ")" + (dir / "in.csv").string() +
                                             R"(" }
       param { key: "columns" value: ")" + columns +
                                             R"(" } }
node { name: "sink" plugin: "null_sink" input_stream: "a" })");
    const auto result = testing::run_cli({"validate", (dir / "g.pbtxt").string()});
    EXPECT_EQ(result.exit_code, 2) << columns << ": " << result.out;
    EXPECT_NE(result.out.find("g.pbtxt:2:1: node 'source': parameter 'columns' (" + columns +
                              "): " + said),
              std::string::npos)
        << result.out;
  }
}

TEST(FileSource, NonUniformTimestampsAreRefusedWithTheLine) {
  const testing::ScratchDir dir("uneven");
  testing::write_text(dir / "t.csv", "0.00,1\n0.01,2\n0.02,3\n0.05,4\n");
  const auto result = testing::run_text(R"(
node { name: "source" plugin: "file_source" output_stream: "a"
       param { key: "path" value: ")" + (dir / "t.csv").string() +
                                            R"(" }
       param { key: "columns" value: "2" } param { key: "time_column" value: "1" } }
node { name: "sink" plugin: "null_sink" input_stream: "a" })",
                                        dir);
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.error.find("t.csv:4: time step 0.03 s differs from 1/sample_rate_hz = 0.01 s"),
            std::string::npos)
      << result.error;
}

}  // namespace
}  // namespace driftflow

namespace driftflow {
namespace {

TEST(CsvReader, AFirstLineWithoutNumbersIsTheHeader) {
  CsvOptions o;
  o.columns = {"accel"};
  EXPECT_EQ(read_all("index,time_s,accel\n0,0,1.5\n1,0.01,2.5\n", o),
            (std::vector<double>{1.5, 2.5}));
  o.columns = {"3"};
  EXPECT_EQ(read_all("index,time_s,accel\n0,0,1.5\n", o), (std::vector<double>{1.5}));
  o.auto_header = false;
  EXPECT_THROW(read_all("index,time_s,accel\n0,0,1.5\n", o), std::runtime_error);
  o.auto_header = true;
  {  // Which line was taken, and what it said, for the source's log.
    std::istringstream in("index,time_s,accel\n0,0,1.5\n");
    CsvReader reader(in, "t.csv", o);
    std::vector<double> values;
    reader.read(10, values);
    EXPECT_EQ(reader.guessed_header_line(), 1u);
    EXPECT_EQ(reader.guessed_header(), "index,time_s,accel");
    std::istringstream nul(std::string("x\0y\n1\n", 6));
    CsvReader escaped(nul, "t.csv", CsvOptions{});
    escaped.read(10, values);
    EXPECT_EQ(escaped.guessed_header(), "x\\x00y");
    CsvOptions by_name;
    by_name.columns = {"nosuch"};
    try {
      read_all("index,accel\n0,1.5\n", by_name);
      FAIL() << "no such column";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "t.csv: no column named 'nosuch' in header line 1 (index, accel)");
    }
    // A first line of malformed numbers is data with an error, not names
    // (before: "1.5.3" was taken as the column names, the sample lost).
    for (const std::string bad : {"1.5.3", "1e", "0x10", "--1"}) {
      try {
        read_all(bad + "\n1\n", CsvOptions{});
        ADD_FAILURE() << bad << " was read as the column names";
      } catch (const std::runtime_error& e) {
        EXPECT_EQ(std::string(e.what()).rfind("t.csv:1: field 1 ", 0), 0u) << e.what();
      }
    }
    std::istringstream numbers("0,0,1.5\n");
    CsvReader plain(numbers, "t.csv", o);
    plain.read(10, values);
    EXPECT_EQ(plain.guessed_header_line(), 0u);
  }
  try {
    read_all("0,0,1.5\nx,y,z\n", o);
    FAIL() << "only the first line may be a header";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "t.csv:2: field 3 'z' is not a number");
  }
}

}  // namespace
}  // namespace driftflow

namespace driftflow {
namespace {

// A UTF-8 byte-order mark (what spreadsheet tools on Windows write first)
// is not part of the first number or of the first header name; UTF-16 text
// is refused with what it is, never read as numbers.
TEST(CsvReader, AUtf8ByteOrderMarkIsSkippedAndUtf16IsRefused) {
  const std::string bom = "\xEF\xBB\xBF";
  CsvOptions o;
  EXPECT_EQ(read_all(bom + "1.5\n2.5\n", o), (std::vector<double>{1.5, 2.5}));
  o.columns = {"accel"};
  EXPECT_EQ(read_all(bom + "accel,t\n1.5,0\n2.5,1\n", o), (std::vector<double>{1.5, 2.5}));
  o.skip_lines = 1;
  o.header_line = 1;
  EXPECT_EQ(read_all(bom + "accel;t\n1.5;0\n", o), (std::vector<double>{1.5}));
  EXPECT_THROW(read_all("1,2\n" + bom + "3,4\n", CsvOptions{}), std::runtime_error)
      << "a mark inside the file is not skipped";
  try {
    read_all(std::string("\xFF\xFE"
                         "1\0\n\0",
                         6),
             CsvOptions{});
    FAIL() << "UTF-16 read as text";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(),
                 "t.csv:1: the file is UTF-16 text (byte-order mark FF FE); save it as UTF-8 or "
                 "ASCII text");
  }
}

}  // namespace
}  // namespace driftflow

namespace driftflow {
namespace {

using file_source::CsvPosition;

// A checkpoint's position, taken after each batch, put into a reader of the
// same text: the rest reads as in the uninterrupted reader, whatever the
// header, line ends, blank lines or skipped rows before it.
TEST(CsvReader, APositionGoesOnWhereTheReaderWas) {
  const std::string text =
      "\xEF\xBB\xBF"
      "t,x\r\n0,1\r\n\r\n1,oops\r\n2,3\r\n3,4\r\n4,5\r\n5,6";  // no final line end
  CsvOptions o;
  o.columns = {"x"};
  o.skip_malformed = true;
  const auto whole = read_all(text, o);
  ASSERT_EQ(whole, (std::vector<double>{1, 3, 4, 5, 6}));
  for (std::size_t batches = 0; batches <= 3; ++batches) {
    std::istringstream in(text);
    CsvReader reader(in, "t.csv", o);
    std::vector<double> values;
    for (std::size_t b = 0; b < batches; ++b) reader.read(2, values);
    const CsvPosition at = reader.position();
    std::istringstream again(text);
    CsvReader resumed(again, "t.csv", o);
    resumed.seek(at);
    while (resumed.read(2, values) > 0) {
    }
    EXPECT_EQ(values, whole) << "after " << batches << " batches";
    EXPECT_EQ(resumed.malformed_rows(), 1u);
    EXPECT_EQ(resumed.position().offset, text.size());
  }
}

TEST(BinaryReader, SeekGoesOnFromASample) {
  const testing::ScratchDir dir("binary_seek");
  std::vector<double> samples(3000);
  for (std::size_t i = 0; i < samples.size(); ++i) samples[i] = 0.5 * static_cast<double>(i);
  {
    std::ofstream out(dir / "x.f64", std::ios::binary);
    out.write(reinterpret_cast<const char*>(samples.data()),
              static_cast<std::streamsize>(samples.size() * sizeof(double)));
  }
  BinaryReader reader((dir / "x.f64").string(), file_source::SampleFormat::kFloat64, 2);
  std::vector<double> values;
  reader.read(700, values);  // past the reader's first chunk read-ahead
  reader.seek(1000);
  values.clear();
  while (reader.read(300, values) > 0) {
  }
  EXPECT_EQ(values, std::vector<double>(samples.begin() + 2000, samples.end()));
  EXPECT_THROW(reader.seek(1501), std::runtime_error);
}

}  // namespace
}  // namespace driftflow
