#include "geometry/file_io.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "geometry/error.h"

namespace mv {
namespace {
namespace fs = std::filesystem;

class FileIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mv_file_io_" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
  }
  static std::string problem_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return e.problem();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(FileIo, SizesAreCheckedBeforeReading) {
  const std::string f = write("f.txt", "0123456789");
  EXPECT_EQ(read_file(f, 10), "0123456789");
  EXPECT_EQ(problem_of([&] { read_file(f, 9); }), "is 10 bytes, more than the 9 bytes limit for this kind of file");
  const std::string sparse = write("sparse.bin", "x");
  fs::resize_file(sparse, std::uintmax_t{3} << 30);  // 3 GB of holes: refused without reading
  EXPECT_EQ(problem_of([&] { read_file(sparse); }), "is 3.0 GB, more than the 256.0 MB limit for this kind of file");
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0600), 0);
  EXPECT_EQ(problem_of([&] { read_file(path("fifo")); }), "is a FIFO, expected a regular file");
}

TEST_F(FileIo, AtomicWritesNeverReplaceAFifoOrAFolder) {
  ASSERT_EQ(::mkfifo(path("out.png").c_str(), 0600), 0);
  EXPECT_EQ(problem_of([&] { write_file_atomically(path("out.png"), "data"); }), "exists and is a FIFO; refusing to replace it");
  EXPECT_TRUE(fs::is_fifo(path("out.png")));
  fs::create_symlink(path("out.png"), path("link.png"));
  EXPECT_EQ(problem_of([&] { write_file_atomically(path("link.png"), "data"); }), "is a link to a FIFO; refusing to replace it");
  fs::create_directory(path("folder"));
  EXPECT_EQ(problem_of([&] { write_file_atomically(path("folder"), "data"); }), "is a directory, cannot write a file there");
  write_file_atomically(path("plain.txt"), "new");
  EXPECT_EQ(read_file(path("plain.txt")), "new");
}

TEST_F(FileIo, StaleTemporariesOfDeadProcessesAreRemovedAndLiveOnesKept) {
  // A pid that is certainly dead: a child that has exited and been reaped.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const std::string stale = write(".r.yaml.tmp" + std::to_string(dead), "half");
  const std::string live = write(".r.yaml.tmp" + std::to_string(::getppid()), "someone else's");
  const std::string other = write(".s.yaml.tmp" + std::to_string(dead), "another file's");
  EXPECT_TRUE(is_temporary_name(fs::path(stale).filename().string()));
  EXPECT_FALSE(is_temporary_name("r.yaml"));
  EXPECT_FALSE(is_temporary_name(".r.yaml.tmp"));
  write_file_atomically(path("r.yaml"), "whole");
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_EQ(read_file(path("r.yaml")), "whole");
}

TEST_F(FileIo, OutputsThatAreInputsAreRefusedThroughLinksAndDotDot) {
  const std::string in = write("scene.yaml", "x");
  fs::create_directory(path("sub"));
  fs::create_symlink(in, path("alias.yaml"));
  for (const std::string& out : {in, path("sub/../scene.yaml"), path("alias.yaml")})
    EXPECT_NE(problem_of([&] { require_output_distinct(out, {in}, "--out"); }).find("is also an input of this run"),
              std::string::npos)
        << out;
  EXPECT_EQ(problem_of([&] { require_output_distinct(path("new.yaml"), {in}, "--out"); }), "");
  EXPECT_EQ(problem_of([&] { require_output_distinct(path("new.yaml"), {path("missing.yaml")}, "--out"); }), "");
}

}  // namespace
}  // namespace mv
