// AtomicFile: the target holds the old bytes or the new ones, never a mix, and no temporary is left behind.
// (Full-disk cases, which need a small file system, run in tests/hostile/ on a tmpfs.)
#include "stereorig/core/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "stereorig/core/error.h"

namespace stereorig {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("stereorig-atomic-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string Read(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  static void Put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
  int Entries() const { return static_cast<int>(std::distance(fs::directory_iterator(dir_), {})); }

  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesTheWholeFileAndLeavesNoTemporary) {
  const fs::path p = dir_ / "cam.yaml";
  WriteFileAtomically(p.string(), "new contents\n");
  EXPECT_EQ(Read(p), "new contents\n");
  EXPECT_EQ(Entries(), 1);
}

TEST_F(AtomicFileTest, TheTargetKeepsItsOldBytesUntilCommit) {
  const fs::path p = dir_ / "cloud.ply";
  Put(p, "old");
  {
    AtomicFile f(p.string());
    f.Write("new, long enough to be seen if it leaked");
    EXPECT_EQ(Read(p), "old");  // written so far only to the temporary
    EXPECT_EQ(Entries(), 2);
    // No Commit(): an exception between writes ends here.
  }
  EXPECT_EQ(Read(p), "old");
  EXPECT_EQ(Entries(), 1);  // the temporary is gone
}

TEST_F(AtomicFileTest, ReplacesAnExistingFileAndKeepsItsPermissions) {
  const fs::path p = dir_ / "d.pfm";
  Put(p, "old");
  ASSERT_EQ(::chmod(p.c_str(), 0640), 0);
  WriteFileAtomically(p.string(), "new");
  EXPECT_EQ(Read(p), "new");
  struct stat st{};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
}

TEST_F(AtomicFileTest, ANewFileGetsTheUmasksPermissions) {
  const mode_t old = ::umask(027);
  const fs::path p = dir_ / "new.txt";
  WriteFileAtomically(p.string(), "x");
  ::umask(old);
  struct stat st{};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);  // 0666 & ~027, not mkstemp's 0600
}

TEST_F(AtomicFileTest, WritesThroughASymlink) {
  const fs::path real = dir_ / "real.yaml", link = dir_ / "link.yaml";
  Put(real, "old");
  fs::create_symlink(real, link);
  WriteFileAtomically(link.string(), "new");
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(Read(real), "new");
}

TEST_F(AtomicFileTest, RefusesBadTargetsBeforeCreatingAnything) {
  const auto message = [](const std::string& path) {
    try {
      WriteFileAtomically(path, "x");
    } catch (const DeviceError& e) {
      return std::string(e.what());
    }
    return std::string("no DeviceError");
  };
  EXPECT_NE(message((dir_ / "missing" / "x.png").string()).find("does not exist"), std::string::npos);
  EXPECT_NE(message(dir_.string()).find("is a directory"), std::string::npos);
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  EXPECT_NE(message((dir_ / "fifo").string()).find("not a regular file"), std::string::npos);
  EXPECT_THROW(WriteFileAtomically("", "x"), InvalidArgument);
  EXPECT_THROW(WriteFileAtomically(std::string("a\0b", 3), "x"), InvalidArgument);
  EXPECT_EQ(Entries(), 1);  // only the FIFO
}

TEST_F(AtomicFileTest, CommitTwiceIsAnError) {
  AtomicFile f((dir_ / "x").string());
  f.Write("x");
  f.Commit();
  EXPECT_THROW(f.Commit(), DeviceError);
  EXPECT_THROW(f.Write("y"), DeviceError);
  EXPECT_EQ(Read(dir_ / "x"), "x");
}

}  // namespace
}  // namespace stereorig
