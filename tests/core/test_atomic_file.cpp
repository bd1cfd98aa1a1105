// io::publish_file / write_file_atomic: whole or nothing, the old file kept on every failure, no temporary left.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/atomic_file.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {
std::size_t entries(const fs::path& d) {
  std::size_t n = 0;
  for (auto it = fs::directory_iterator(d); it != fs::directory_iterator(); ++it) ++n;
  return n;
}
}  // namespace

TEST(AtomicFile, TemporaryIsAHiddenSiblingWithTheSameExtension) {
  const std::string t = io::temporary_sibling("/a/b/view.png");
  EXPECT_EQ(fs::path(t).parent_path(), fs::path("/a/b"));
  EXPECT_EQ(fs::path(t).extension(), ".png");
  EXPECT_EQ(fs::path(t).filename().string().rfind(".view.tmp-", 0), 0u) << t;
}

TEST(AtomicFile, WritesExactBytesAndReplacesAnOldFile) {
  const fs::path d = test_util::fresh_dir("atomic", "write");
  const fs::path f = d / "out.bin";
  const std::string bytes("a\0b\r\n\xff", 6);
  io::write_file_atomic(f.string(), bytes);
  EXPECT_EQ(test_util::read_bytes(f), bytes);
  io::write_file_atomic(f.string(), "second");
  EXPECT_EQ(test_util::read_bytes(f), "second");
  EXPECT_EQ(entries(d), 1u);  // no temporary left behind
}

TEST(AtomicFile, AFailingWriterLeavesTheOldFileAndNoTemporary) {
  const fs::path d = test_util::fresh_dir("atomic", "throw");
  const fs::path f = d / "table.md";
  io::write_file_atomic(f.string(), "old");
  EXPECT_THROW(io::publish_file(f.string(),
                                [](const std::string& tmp) {
                                  std::ofstream(tmp) << "half of the new";
                                  throw std::runtime_error("writer failed");
                                }),
               std::runtime_error);
  EXPECT_EQ(test_util::read_bytes(f), "old");
  EXPECT_EQ(entries(d), 1u);
}

TEST(AtomicFile, AFailedRenameNamesThePathAndRemovesTheTemporary) {
  const fs::path d = test_util::fresh_dir("atomic", "rename");
  const fs::path target = d / "occupied";  // a non-empty folder: a file cannot be renamed onto it
  fs::create_directories(target / "inside");
  try {
    io::write_file_atomic(target.string(), "x");
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(target / "inside"));
  EXPECT_EQ(entries(d), 1u);
}

TEST(AtomicFile, AnUnwritableFolderIsAnIoError) {
  const fs::path f = test_util::fresh_dir("atomic", "missing") / "no" / "such" / "folder" / "f.txt";
  EXPECT_THROW(io::write_file_atomic(f.string(), "x"), IoError);
  EXPECT_FALSE(fs::exists(f));
}
