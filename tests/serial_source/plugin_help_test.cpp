// `driftflow plugins serial_source`: parameter ranges as a user writes them,
// integers for int parameters and plain decimals for doubles.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

TEST(SerialSourceHelp, RangesPrintIntegersAsIntegers) {
  if (!fs::exists(DRIFTFLOW_CLI)) GTEST_SKIP() << "driftflow CLI not built: " << DRIFTFLOW_CLI;
  const auto out =
      fs::temp_directory_path() / ("driftflow_serial_help_" + std::to_string(::getpid()) + ".txt");
  const std::string cmd = std::string(DRIFTFLOW_CLI) + " plugins serial_source --plugin-path " +
                          DRIFTFLOW_PLUGIN_DIR + " >" + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::stringstream text;
  text << std::ifstream(out).rdbuf();
  fs::remove(out);
  const std::string help = text.str();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << help;
  EXPECT_NE(help.find("allowed: [64, 16777216]"), std::string::npos) << help;  // bad_window_bytes
  EXPECT_NE(help.find("allowed: [1, 1000]"), std::string::npos) << help;       // poll_ms
  EXPECT_NE(help.find("allowed: [0, 1]"), std::string::npos) << help;          // max_bad_fraction
  EXPECT_NE(help.find("allowed: [1e-06, 1e+09]"), std::string::npos) << help;  // shortest
  EXPECT_EQ(help.find(".000000"), std::string::npos) << help;
}

}  // namespace
