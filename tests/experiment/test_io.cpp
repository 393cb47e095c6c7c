// Atomic file writes: content, parent creation, overwrite, no leftovers, clear errors.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "experiment/io.hpp"

namespace frugal::experiment {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("frugal_test_io_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

TEST(WriteFileAtomic, WritesCreatesParentsAndOverwrites) {
  const fs::path dir = fresh_dir("write");
  const std::string path = (dir / "a" / "b" / "out.txt").string();
  write_file_atomic(path, "first\n");
  EXPECT_EQ(read_file(path), "first\n");
  std::string big(1 << 20, 'x');
  big[12345] = '\0';  // binary-safe
  write_file_atomic(path, big);
  EXPECT_EQ(read_file(path), big);
  // Only the destination remains: no temporary file left behind.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "a" / "b")) ++entries;
  EXPECT_EQ(entries, 1);
  fs::remove_all(dir);
}

TEST(WriteFileAtomic, ErrorsNameThePath) {
  const fs::path dir = fresh_dir("errors");
  fs::create_directories(dir);
  write_file_atomic((dir / "file").string(), "x");
  // A parent that is a regular file cannot become a directory.
  try {
    write_file_atomic((dir / "file" / "child.txt").string(), "y");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_file_atomic("", "x"), std::runtime_error);
  EXPECT_THROW(read_file((dir / "missing").string()), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace frugal::experiment
