#pragma once
// Files written in full or not at all. Every writer of the library (camera files, images, point clouds, the
// recorder's index) goes through AtomicFile, so a full disk, a killed process or a failing encoder never leaves
// a truncated file where the user's old one was.
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace stereorig {

// The bytes go to a temporary file in the target's folder (so the rename cannot cross file systems); Commit()
// checks every write, flushes, fsyncs, closes and renames it over the target. Until Commit() returns the target is
// untouched; the destructor removes a temporary that was not committed. Every failure throws DeviceError (Python:
// OSError) naming the target and the system's reason, e.g. "out/cam.yaml: cannot write: No space left on device".
class AtomicFile {
 public:
  // Refuses (DeviceError) a target that is a directory or whose folder is missing or not writable. Without
  // `sync` Commit() skips the fsync: still whole or absent after a crash of the process, not after a power cut
  // (a recorder's frames, which its synced index commits).
  explicit AtomicFile(std::string path, bool sync = true);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void Write(const void* data, std::size_t size);
  void Write(std::string_view text) { Write(text.data(), text.size()); }
  // For writers that format with fprintf: their errors are caught by Commit() (ferror, fflush, fclose).
  std::FILE* stream() { return file_; }

  void Commit();

  const std::string& path() const { return path_; }
  // The temporary's name: a library that can only write to a file name (OpenCV's EXR encoder) writes here.
  const std::string& temp_path() const { return temp_; }

 private:
  [[noreturn]] void Fail(const char* what, int error_number);

  std::string path_;
  std::string temp_;
  std::FILE* file_ = nullptr;
  bool sync_ = true;
  bool finished_ = false;
};

// The whole file in one call: AtomicFile, Write, Commit.
void WriteFileAtomically(const std::string& path, std::string_view bytes, bool sync = true);

// DeviceError (Python: OSError) unless `path` can be created or replaced: not a directory, its folder exists and
// is writable. The command line checks its outputs with it before any work starts.
void CheckWritablePath(const std::string& path, const char* argument);

}  // namespace stereorig
