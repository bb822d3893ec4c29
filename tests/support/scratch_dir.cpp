#include "scratch_dir.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <iostream>

namespace driftflow::testing {

namespace {

// Characters that are safe in a file name whatever the test is called
// (parameterised tests have '/' in their names).
std::string file_name_part(std::string text) {
  for (char& c : text) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') c = '_';
  }
  return text;
}

}  // namespace

ScratchDir::ScratchDir(const std::string& name) {
  // The counter keeps two folders of the same name in one test apart.
  static std::atomic<int> counter{0};
  std::string id =
      "driftflow_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" + name;
  if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info()) {
    id += std::string("_") + info->test_suite_name() + "_" + info->name();
  }
  path_ = std::filesystem::temp_directory_path() / file_name_part(id);
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  if (info != nullptr && info->result()->Failed()) {
    std::cerr << "scratch folder kept for the failed test: " << path_.string() << '\n';
    return;
  }
  std::error_code ec;  // a folder still in use (a mount point) is left, not an error
  std::filesystem::remove_all(path_, ec);
}

}  // namespace driftflow::testing
