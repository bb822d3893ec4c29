#pragma once
// Which file a replay reads, for checkpoints (docs/checkpoint.md): taken
// once from the file as opened, saved with the checkpoint, and compared at
// a resume, so that a record replaced, touched or copied is refused, named,
// rather than spliced onto the one the checkpoint read.
#include <cstdint>
#include <string>

namespace driftflow::file_source {

// What a checkpoint notes of the file, so that a resume refuses a file that
// changed: which file it is (device and inode), its size, its modification
// time and a hash of its first bytes (cheap, and catches a file replaced by
// another of the same size). Taken once, from the file as opened at the
// start, not from the path at each save: a file renamed, replaced or
// deleted mid-run is still the one the reader holds, and the checkpoint
// describes that one.
struct FileIdentity {
  std::uint64_t device = 0;
  std::uint64_t inode = 0;
  std::uint64_t size = 0;
  std::int64_t modified_ns = 0;  // since the epoch
  std::uint64_t head_hash = 0;
};

// The identity of the open file `fd` (named `path` in messages).
FileIdentity identify(int fd, const std::string& path);
// Opens `path` and takes its identity; a regular file only (a pipe would
// lose the bytes hashed). The file readers open the path again themselves:
// `confirm_same_file` checks afterwards that the path still names this file.
FileIdentity identify_path(const std::string& path);
void confirm_same_file(const std::string& path, const FileIdentity& id);
// Throws, naming what differs, unless the file a resumed run opened (`now`)
// is the one the checkpoint read (`saved`) and holds the byte the replay
// goes on from (`position`).
void expect_same_file(const std::string& path, const FileIdentity& saved, const FileIdentity& now,
                      std::uint64_t position);

}  // namespace driftflow::file_source
