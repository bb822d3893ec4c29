#include "file_identity.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace driftflow::file_source {

constexpr std::size_t kHeadBytes = 64 * 1024;

FileIdentity identify(int fd, const std::string& path) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    throw std::runtime_error(path + ": cannot stat: " + std::strerror(errno));
  }
  FileIdentity id;
  id.device = static_cast<std::uint64_t>(st.st_dev);
  id.inode = static_cast<std::uint64_t>(st.st_ino);
  id.size = static_cast<std::uint64_t>(st.st_size);
  id.modified_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 +
                   static_cast<std::int64_t>(st.st_mtim.tv_nsec);
  std::vector<char> head(static_cast<std::size_t>(std::min<std::uint64_t>(id.size, kHeadBytes)));
  std::size_t done = 0;
  while (done < head.size()) {
    const ssize_t got =
        ::pread(fd, head.data() + done, head.size() - done, static_cast<off_t>(done));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw std::runtime_error(path + ": cannot read: " + std::strerror(errno));
    if (got == 0) throw std::runtime_error(path + ": cannot read: shorter than its size");
    done += static_cast<std::size_t>(got);
  }
  id.head_hash = 0xcbf29ce484222325ull;  // FNV-1a
  for (const char c : head) {
    id.head_hash = (id.head_hash ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  }
  return id;
}

FileIdentity identify_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  try {
    const FileIdentity id = identify(fd, path);
    ::close(fd);
    return id;
  } catch (...) {
    ::close(fd);
    throw;
  }
}

void confirm_same_file(const std::string& path, const FileIdentity& id) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || static_cast<std::uint64_t>(st.st_dev) != id.device ||
      static_cast<std::uint64_t>(st.st_ino) != id.inode) {
    throw std::runtime_error(path + ": the file was replaced while it was being opened");
  }
}

// `saved`: the identity the checkpoint holds; `now`: that of the file this
// run opened at the path; `position`: the byte the checkpoint goes on from.
//
// The inode is compared, the device is not. Another inode with the same
// size, time and first bytes is another file (a copy made with `cp -p` or
// `rsync -a`, a replacement that kept the time): its bytes after the first
// 64 KiB are not checked, so it is refused; a file moved away and back in
// place keeps its inode and is accepted. The device number is left out
// because it is not stable: device-mapper, btrfs, NFS and container
// overlays can number the same disk differently after a reboot, and a
// resume after a power loss is the case checkpoints exist for.
void expect_same_file(const std::string& path, const FileIdentity& saved, const FileIdentity& now,
                      std::uint64_t position) {
  const std::string at_checkpoint = " at the checkpoint";
  if (now.size < position) {
    throw std::runtime_error(path + ": the file is shorter than" + at_checkpoint + ": " +
                             std::to_string(now.size) + " bytes, was " +
                             std::to_string(saved.size) + ", and the replay goes on from byte " +
                             std::to_string(position) + "; cannot resume");
  }
  std::string what;
  if (now.size != saved.size) {
    what = "it has " + std::to_string(now.size) + " bytes, " + std::to_string(saved.size) +
           at_checkpoint;
  } else if (now.head_hash != saved.head_hash) {
    what = "its first bytes differ from those" + at_checkpoint;
  } else if (now.modified_ns != saved.modified_ns) {
    what = "its modification time differs from that" + at_checkpoint;
  } else if (now.inode != saved.inode) {
    what = "it is another file: inode " + std::to_string(now.inode) + ", " +
           std::to_string(saved.inode) + at_checkpoint +
           "; a copy is refused even with its times kept";
  }
  if (!what.empty()) {
    throw std::runtime_error(path + ": the file changed since the checkpoint (" + what +
                             "); cannot resume a replay of another file");
  }
}

}  // namespace driftflow::file_source
