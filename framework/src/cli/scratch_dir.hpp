#pragma once
// A private folder for the results of a verb that prints them instead of
// keeping them (allan without --out, identify): made by mkdtemp under the
// temporary directory (mode 0700, a name no other process can take first),
// and removed with everything in it when the verb ends. A name made of the
// process id alone could already exist, be another user's symbolic link, or
// be a folder someone else keeps; this one was created here, empty.
#include <filesystem>
#include <string>

namespace driftflow::cli {

class ScratchDir {
 public:
  // Throws std::runtime_error (naming the folder and why) when it cannot be made.
  explicit ScratchDir(const std::string& prefix);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace driftflow::cli
