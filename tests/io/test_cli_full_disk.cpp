/// @file test_cli_full_disk.cpp
/// End to end: `granular run` with its output directory on a full file system (a 400 kB tmpfs)
/// must stop with an error message naming the file and "No space left on device", a non-zero
/// exit code and no crash (HDF5 1.10 used to segfault in its library shutdown after the failed
/// write, exit 139). Tier: unit. Needs root to mount the tmpfs; skipped elsewhere (the write
/// failure paths are covered everywhere by the injected-failure tests of test_hdf5,
/// test_h5md_writer, test_checkpoint and test_atomic_file).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/io/io_test_util.hpp"

namespace granular::io {
namespace {

/// Runs `granular run` on the small scene with output into `out_dir`; the combined stdout and
/// stderr go through `log` (outside the full file system) into ChildResult::err, and the status
/// is the binary's own (no shell in between).
test::ChildResult run_granular(const std::string& out_dir, const std::string& log) {
  const std::string scene = std::string(GRANULAR_SOURCE_DIR) + "/data/scenes/default.toml";
  std::vector<std::string> args = {GRANULAR_BINARY,
                                   "run",
                                   scene,
                                   "--set",
                                   "particles.count=200",
                                   "--set",
                                   "run.equilibration_strain=2",
                                   "--set",
                                   "run.duration_strain=2",
                                   "--set",
                                   "output.snapshot_interval_strain=0.5",
                                   "--set",
                                   "output.checkpoint_interval_strain=1",
                                   "--quiet",
                                   "--out",
                                   out_dir};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) ::_exit(120);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(argv[0], argv.data());
    ::_exit(121);
  }
  return test::wait_for_child(pid, log);
}

TEST(CliFullDisk, RunOnFullTmpfsFailsCleanly) {
  const test::SmallTmpfs fs("400k");
  if (!fs.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const test::ScratchDir dir;  // the log lives outside the full file system
  const std::string out = fs.file("out");
  const test::ChildResult r = run_granular(out, dir.file("log.txt"));
  ASSERT_TRUE(WIFEXITED(r.status)) << "killed by signal " << WTERMSIG(r.status) << ":\n" << r.err;
  EXPECT_NE(WEXITSTATUS(r.status), 0) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(out + "/"), std::string::npos) << "message names no output file:\n" << r.err;
  EXPECT_EQ(r.err.find("infinite loop"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("HDF5-DIAG"), std::string::npos) << r.err;
  // A failed checkpoint write leaves no temporary file behind.
  EXPECT_FALSE(std::filesystem::exists(out + "/checkpoint.h5.tmp"));
}

TEST(CliFullDisk, SameRunSucceedsWithSpace) {
  // The control: the command itself is fine where there is room.
  const test::ScratchDir dir;
  const test::ChildResult r = run_granular(dir.file("out"), dir.file("log.txt"));
  ASSERT_TRUE(WIFEXITED(r.status)) << r.err;
  ASSERT_NE(WEXITSTATUS(r.status), 120) << "cannot write the log";
  ASSERT_NE(WEXITSTATUS(r.status), 121) << "cannot execute " << GRANULAR_BINARY;
  EXPECT_EQ(WEXITSTATUS(r.status), 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.file("out/checkpoint.h5")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("out/trajectory.h5")));
}

}  // namespace
}  // namespace granular::io
