// AtomicFile: temporary in the target's folder, checked writes, fsync, rename.
#include "stereorig/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "stereorig/core/error.h"

namespace stereorig {
namespace {

namespace fs = std::filesystem;

std::string Reason(int error_number) { return std::strerror(error_number); }

// The folder a path's file lives in ("." for a bare name).
std::string FolderOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

// The permission bits a new file gets from this process's umask. Read from /proc (umask() would set it, which
// races with other threads creating files); 022 where /proc is not mounted.
mode_t NewFileMode() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "Umask:") {
      unsigned mask = 022;
      status >> std::oct >> mask;
      return static_cast<mode_t>(0666 & ~mask);
    }
    status.ignore(1 << 16, '\n');
  }
  return 0644;
}

// A symlinked target is written through: the link stays, the file it points to is replaced.
std::string ResolveTarget(const std::string& path) {
  std::error_code ec;
  if (!fs::is_symlink(path, ec)) return path;
  const fs::path resolved = fs::weakly_canonical(path, ec);
  return ec ? path : resolved.string();
}

}  // namespace

void CheckWritablePath(const std::string& path, const char* argument) {
  Require(!path.empty(), argument, "expected a file path, got an empty string");
  Require(path.find('\0') == std::string::npos, argument, "the path contains a NUL byte");
  std::error_code ec;
  const fs::file_status target = fs::status(path, ec);
  if (fs::is_directory(target)) throw DeviceError(path + ": is a directory, expected a file path");
  if (fs::exists(target) && !fs::is_regular_file(target))
    throw DeviceError(path + ": exists and is not a regular file (a device, FIFO or socket); not replacing it");
  const std::string folder = FolderOf(path);
  const fs::file_status dir = fs::status(folder, ec);
  if (!fs::exists(dir)) throw DeviceError(path + ": the folder " + folder + " does not exist");
  if (!fs::is_directory(dir)) throw DeviceError(path + ": " + folder + " is not a folder");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    throw DeviceError(path + ": cannot write into the folder " + folder + ": " + Reason(errno));
}

AtomicFile::AtomicFile(std::string path, bool sync) : path_(ResolveTarget(path)), sync_(sync) {
  CheckWritablePath(path_, "path");
  const fs::path target(path_);
  // ".<name>.tmp-XXXXXX<ext>": hidden, next to the target, and with the target's extension for encoders that
  // pick the format from the file name.
  const std::string ext = target.extension().string();
  std::string pattern = (fs::path(FolderOf(path_)) / ("." + target.filename().string() + ".tmp-XXXXXX" + ext)).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemps(name.data(), static_cast<int>(ext.size()));
  if (fd < 0) throw DeviceError(path_ + ": cannot create a temporary file beside it: " + Reason(errno));
  temp_ = name.data();
  struct stat old{};
  const mode_t mode = ::stat(path_.c_str(), &old) == 0 ? (old.st_mode & 07777) : NewFileMode();
  if (::fchmod(fd, mode) != 0) {
    const int e = errno;
    ::close(fd);
    ::unlink(temp_.c_str());
    throw DeviceError(path_ + ": cannot set the temporary file's permissions: " + Reason(e));
  }
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    const int e = errno;
    ::close(fd);
    ::unlink(temp_.c_str());
    throw DeviceError(path_ + ": cannot open the temporary file: " + Reason(e));
  }
}

AtomicFile::~AtomicFile() {
  if (finished_) return;
  if (file_) std::fclose(file_);
  if (!temp_.empty()) ::unlink(temp_.c_str());
}

void AtomicFile::Fail(const char* what, int error_number) {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  ::unlink(temp_.c_str());
  finished_ = true;  // nothing left for the destructor to remove
  throw DeviceError(path_ + ": cannot " + what + ": " + Reason(error_number ? error_number : EIO));
}

void AtomicFile::Write(const void* data, std::size_t size) {
  if (!file_) throw DeviceError(path_ + ": write after the file was closed");
  if (size == 0) return;
  errno = 0;
  if (std::fwrite(data, 1, size, file_) != size) Fail("write", errno);
}

void AtomicFile::Commit() {
  if (!file_) throw DeviceError(path_ + ": committed twice or after a failure");
  errno = 0;
  if (std::ferror(file_)) Fail("write", errno);
  if (std::fflush(file_) != 0) Fail("write", errno);
  if (sync_ && ::fsync(::fileno(file_)) != 0) Fail("write (fsync)", errno);
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) Fail("write (close)", errno);
  if (::rename(temp_.c_str(), path_.c_str()) != 0) Fail("replace the file", errno);
  finished_ = true;
  if (!sync_) return;
  // The rename itself survives a power cut once the folder is synced; a failure here loses nothing written.
  const int dir = ::open(FolderOf(path_).c_str(), O_RDONLY | O_DIRECTORY);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

void WriteFileAtomically(const std::string& path, std::string_view bytes, bool sync) {
  AtomicFile file(path, sync);
  file.Write(bytes);
  file.Commit();
}

}  // namespace stereorig
