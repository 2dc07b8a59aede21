/// @file test_atomic_file.cpp
/// Atomic file replacement and stale temporary files (sim/io/atomic_file.hpp). Tier: unit. The
/// failure paths run twice: with an injected write failure (always) and on a real full tmpfs
/// (where mounting is allowed).
#include <gtest/gtest.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "sim/io/atomic_file.hpp"
#include "tests/io/io_test_util.hpp"

namespace granular::io {
namespace {

using test::ScratchDir;
using test::SmallTmpfs;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Disarms the write-failure hook when a test ends, whatever happened.
struct HookReset {
  HookReset() = default;
  HookReset(const HookReset&) = delete;
  HookReset& operator=(const HookReset&) = delete;
  ~HookReset() { detail::fail_nth_write_for_testing(0, 0); }
};

/// Runs `f`, expecting a std::system_error whose message contains every one of `parts`.
template <typename F>
void expect_system_error(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const std::system_error& e) {
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, WritesAndReplacesText) {
  const ScratchDir dir;
  const std::string path = dir.file("summary.json");
  write_text_file_atomically(path, "{\"a\": 1}\n");
  EXPECT_EQ(slurp(path), "{\"a\": 1}\n");
  write_text_file_atomically(path, "");
  EXPECT_EQ(slurp(path), "");
  const std::string big(3u << 20, 'q');  // several low-level writes
  write_text_file_atomically(path, big);
  EXPECT_EQ(slurp(path), big);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(AtomicFile, InjectedWriteFailureKeepsPreviousFileAndRemovesTemp) {
  const HookReset reset;
  const ScratchDir dir;
  const std::string path = dir.file("summary.json");
  write_text_file_atomically(path, "old\n");
  const std::string big(3u << 20, 'n');
  for (int nth : {1, 2}) {
    detail::fail_nth_write_for_testing(nth, ENOSPC);
    expect_system_error([&] { write_text_file_atomically(path, big); },
                        {path + ".tmp", "No space left on device"});
    EXPECT_EQ(slurp(path), "old\n");
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  }
  // The hook fires once: the next write succeeds.
  write_text_file_atomically(path, "new\n");
  EXPECT_EQ(slurp(path), "new\n");
}

TEST(AtomicFile, UnwritableDirectoryIsReported) {
  const ScratchDir dir;
  const std::string path = dir.file("missing_dir/summary.json");
  expect_system_error([&] { write_text_file_atomically(path, "x"); },
                      {path + ".tmp", "No such file or directory"});
}

TEST(AtomicFile, FullFileSystemIsReported) {
  const SmallTmpfs fs("64k");
  if (!fs.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const std::string path = fs.file("summary.json");
  write_text_file_atomically(path, "old\n");
  const std::string big(1u << 20, 'b');  // larger than the file system
  expect_system_error([&] { write_text_file_atomically(path, big); },
                      {path + ".tmp", "No space left on device"});
  EXPECT_EQ(slurp(path), "old\n");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(AtomicFile, StaleTempFilesOfOutputsAreRemoved) {
  const ScratchDir dir;
  for (const char* name : {"checkpoint.h5.tmp", "summary.json.tmp", "trajectory.h5.tmp"}) {
    std::ofstream(dir.file(name)) << "partial";
  }
  for (const char* name : {"notes.tmp", "checkpoint.h5", "data.bin.tmp"}) {
    std::ofstream(dir.file(name)) << "keep";
  }
  std::filesystem::create_directory(dir.file("sub.json.tmp"));  // not a regular file: kept
  remove_stale_temp_files(dir.path().string());
  EXPECT_FALSE(std::filesystem::exists(dir.file("checkpoint.h5.tmp")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("summary.json.tmp")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("trajectory.h5.tmp")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("notes.tmp")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("checkpoint.h5")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("data.bin.tmp")));
  EXPECT_TRUE(std::filesystem::is_directory(dir.file("sub.json.tmp")));
  EXPECT_NO_THROW(remove_stale_temp_files(dir.file("does_not_exist")));
}

}  // namespace
}  // namespace granular::io
