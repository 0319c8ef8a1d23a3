// write_file_atomically: a file appears whole or not at all, a failure names the path and the
// reason, leaves no temporary behind and an existing file untouched.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("intrude_atomic_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    target_ = dir_ / "result.json";
    std::ofstream(target_) << "old contents\n";
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(dir_);
  }
  // The message of the RunError the write throws ("" if it does not throw).
  std::string failure_of(const fs::path& path, const std::string& content) {
    try {
      intrude::write_file_atomically(path.string(), content);
    } catch (const intrude::RunError& e) {
      return e.what();
    }
    return "";
  }
  void expect_target_untouched() {
    EXPECT_EQ(slurp(target_), "old contents\n");
    EXPECT_FALSE(fs::is_regular_file(intrude::temporary_path_of(target_.string())));
  }
  fs::path dir_, target_;
};

TEST_F(AtomicFile, ReplacesTheFileAndLeavesNoTemporary) {
  intrude::write_file_atomically(target_.string(), "new contents\n");
  EXPECT_EQ(slurp(target_), "new contents\n");
  EXPECT_FALSE(fs::exists(intrude::temporary_path_of(target_.string())));
  intrude::write_file_atomically((dir_ / "empty").string(), "");
  EXPECT_TRUE(fs::is_regular_file(dir_ / "empty"));
  EXPECT_EQ(fs::file_size(dir_ / "empty"), 0u);
}

TEST_F(AtomicFile, ReadOnlyFolderNamesThePathAndKeepsTheOldFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: folder permissions are not enforced";
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec, fs::perm_options::replace);
  const std::string message = failure_of(target_, "new contents\n");
  EXPECT_NE(message.find(target_.string()), std::string::npos) << message;
  EXPECT_NE(message.find("Permission denied"), std::string::npos) << message;
  fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
  expect_target_untouched();
}

// A full disk, as root too: the temporary name is a link to /dev/full, where every write fails
// with ENOSPC.
TEST_F(AtomicFile, FullDiskNamesThePathAndKeepsTheOldFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  fs::create_symlink("/dev/full", intrude::temporary_path_of(target_.string()));
  const std::string message = failure_of(target_, std::string(1 << 16, 'x'));
  EXPECT_NE(message.find(target_.string()), std::string::npos) << message;
  EXPECT_NE(message.find("disk is full"), std::string::npos) << message;
  expect_target_untouched();
  EXPECT_FALSE(fs::is_symlink(intrude::temporary_path_of(target_.string())));
  EXPECT_TRUE(fs::exists("/dev/full"));
}

// Two processes writing one file at once (the array tasks of one study write its summary): each
// write succeeds and the file is always one writer's whole contents.
TEST_F(AtomicFile, TwoProcessesWritingOneFileAtOnceBothSucceed) {
  const std::string a(4096, 'a'), b(8192, 'b');
  auto failures_writing = [&](const std::string& contents) {
    int failures = 0;
    for (int k = 0; k < 300; ++k) {
      try {
        intrude::write_file_atomically(target_.string(), contents);
      } catch (...) {
        ++failures;
      }
    }
    return failures;
  };
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(failures_writing(b) == 0 ? 0 : 1);
  EXPECT_EQ(failures_writing(a), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the other writer failed";
  std::ifstream in(target_);
  const std::string contents((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(contents == a || contents == b) << contents.size() << " bytes";
}

TEST_F(AtomicFile, MissingFolderNamesThePath) {
  const fs::path path = dir_ / "no-such-folder" / "result.json";
  const std::string message = failure_of(path, "x");
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_NE(message.find("No such file or directory"), std::string::npos) << message;
}

// The rename fails (the target is a non-empty folder): the temporary is removed.
TEST_F(AtomicFile, FailedRenameRemovesTheTemporary) {
  const fs::path path = dir_ / "occupied";
  fs::create_directories(path / "inside");
  const std::string message = failure_of(path, "x");
  EXPECT_NE(message.find("rename"), std::string::npos) << message;
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(intrude::temporary_path_of(path.string())));
  EXPECT_TRUE(fs::is_directory(path / "inside"));
}

}  // namespace
