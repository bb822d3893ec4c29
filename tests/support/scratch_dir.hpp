#pragma once
// A scratch folder for one test: fresh and empty, unique to this process
// and test, under the system temp folder (TMPDIR), removed when the test
// is done with it.
#include <filesystem>
#include <string>

namespace driftflow::testing {

class ScratchDir {
 public:
  // `name` tells two folders of one test apart and shows in the path.
  explicit ScratchDir(const std::string& name);
  // Removes the folder, unless the test has failed: then it is kept (and
  // its path printed) for the logs and outputs a failure is explained by.
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  operator const std::filesystem::path&() const { return path_; }  // NOLINT: used as a path
  std::filesystem::path operator/(const std::filesystem::path& child) const {
    return path_ / child;
  }
  std::string string() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace driftflow::testing
