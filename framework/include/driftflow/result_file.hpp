#pragma once
// Result files are written atomically (temporary file in the same folder,
// then rename), so a crash or a full disk never leaves a truncated result
// where a good one was expected.
#include <filesystem>
#include <string>
#include <string_view>

namespace driftflow {

// Writes `content` to `path` atomically; throws std::runtime_error naming
// the path and the reason on any failure (the old file, if any, survives).
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

// How a node names a result file in its log: relative to its output folder
// (`allan.json`). That folder is the run's staging folder, renamed into the
// --out folder when the run is published, so its full path would name a
// file that is gone by then. A file outside it keeps its full path.
inline std::string result_file_name(const std::filesystem::path& output_dir,
                                    const std::filesystem::path& file) {
  const std::filesystem::path relative =
      file.lexically_normal().lexically_relative(output_dir.lexically_normal());
  if (relative.empty() || *relative.begin() == "..") return file.string();
  return relative.string();
}

}  // namespace driftflow
