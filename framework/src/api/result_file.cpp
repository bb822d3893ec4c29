#include "driftflow/result_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace driftflow {

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  auto fail = [&](const std::string& what) {
    throw std::runtime_error("cannot write " + path.string() + ": " + what + ": " +
                             std::strerror(errno));
  };
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  std::FILE* file = std::fopen(tmp.c_str(), "wb");
  if (file == nullptr) fail("open");
  const bool written = std::fwrite(content.data(), 1, content.size(), file) == content.size();
  // fflush + fsync before rename: rename must never publish unwritten data.
  const bool flushed = written && std::fflush(file) == 0 && ::fsync(::fileno(file)) == 0;
  const int saved = errno;
  std::fclose(file);
  if (!flushed) {
    errno = saved;
    std::filesystem::remove(tmp);
    fail("write");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot write " + path.string() + ": rename: " + ec.message());
  }
}

}  // namespace driftflow
