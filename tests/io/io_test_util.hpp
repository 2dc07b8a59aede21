#pragma once
/// @file io_test_util.hpp
/// Shared helpers of the tests/io tests: a per-test scratch directory, deterministic states,
/// bitwise comparison of doubles.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "sim/core/state.hpp"

namespace granular::io::test {

/// Fresh directory under the system temp dir, removed at destruction.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("granular_io_") + info->test_suite_name() + "_" + info->name() +
                       "_" + std::to_string(static_cast<long long>(::getpid()));
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// A small tmpfs mounted on a fresh directory (a full disk on demand), unmounted at destruction.
/// Mounting needs root (CAP_SYS_ADMIN); mounted() is false where it is not allowed and tests
/// then GTEST_SKIP.
class SmallTmpfs {
 public:
  explicit SmallTmpfs(const std::string& size) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("granular_tmpfs_") + info->test_suite_name() + "_" +
                       info->name() + "_" + std::to_string(static_cast<long long>(::getpid()));
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::create_directories(path_);
    const std::string options = "size=" + size;
    mounted_ = ::mount("tmpfs", path_.c_str(), "tmpfs", 0, options.c_str()) == 0;
  }
  SmallTmpfs(const SmallTmpfs&) = delete;
  SmallTmpfs& operator=(const SmallTmpfs&) = delete;
  ~SmallTmpfs() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  [[nodiscard]] bool mounted() const { return mounted_; }
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  bool mounted_ = false;
};

/// Fills the file system holding `dir` until a write fails (ENOSPC); returns the filler's path.
inline std::string fill_file_system(const std::filesystem::path& dir) {
  const std::string filler = (dir / "filler").string();
  std::FILE* f = std::fopen(filler.c_str(), "wb");
  if (f == nullptr) return filler;
  const std::vector<char> block(4096, 'x');
  while (std::fwrite(block.data(), 1, block.size(), f) == block.size()) {
  }
  std::fclose(f);
  return filler;
}

/// Descriptor under which this process has `path` open (-1 when it has not).
inline int descriptor_of(const std::string& path) {
  const std::string want = std::filesystem::weakly_canonical(path).string();
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    if (std::filesystem::read_symlink(entry.path(), ec).string() == want) {
      return std::stoi(entry.path().filename().string());
    }
  }
  return -1;
}

/// Points descriptor `fd` at /dev/full: from now on every write through it fails with ENOSPC,
/// as on a full disk, wherever the test runs.
inline bool make_writes_fail(int fd) {
  const int full = ::open("/dev/full", O_WRONLY);
  if (full < 0 || fd < 0) return false;
  const bool ok = ::dup2(full, fd) == fd;
  ::close(full);
  return ok;
}

/// Result of run_in_child: how the child ended and what it wrote to stderr.
struct ChildResult {
  int status = 0;
  std::string err;
  [[nodiscard]] bool exited_with(int code) const {
    return WIFEXITED(status) && WEXITSTATUS(status) == code;
  }
  [[nodiscard]] std::string describe() const {
    std::string s = WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status))
                                        : "exit code " + std::to_string(WEXITSTATUS(status));
    return s + "; stderr:\n" + err;
  }
};

/// Waits for child `pid` and returns how it ended with what it wrote to `log`.
inline ChildResult wait_for_child(pid_t pid, const std::string& log) {
  ChildResult r;
  if (::waitpid(pid, &r.status, 0) != pid) ADD_FAILURE() << "waitpid failed for child " << pid;
  std::ifstream in(log);
  std::ostringstream text;
  text << in.rdbuf();
  r.err = text.str();
  return r;
}

/// Runs `body` (returning the exit code) in a forked child and ends the child with std::exit,
/// so that HDF5's library shutdown (an atexit handler) runs there: a crash or a complaint of the
/// shutdown shows in the result instead of killing the test binary.
template <typename F>
ChildResult run_in_child(const std::filesystem::path& dir, F&& body) {
  const std::string log = (dir / "child_stderr.txt").string();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (std::freopen(log.c_str(), "w", stderr) == nullptr) std::_Exit(98);
    int code = 99;
    try {
      code = body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "unexpected exception: %s\n", e.what());
      code = 97;
    }
    std::exit(code);
  }
  return wait_for_child(pid, log);
}

/// A child that hit a write failure exited 0 (its checks passed), named the file, and printed
/// neither HDF5's diagnostic stack nor its shutdown complaint.
inline void expect_clean_failure(const ChildResult& r, const std::string& path) {
  EXPECT_TRUE(r.exited_with(0)) << r.describe();
  EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("HDF5-DIAG"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("infinite loop"), std::string::npos) << r.err;
}

/// Deterministic particle state with all fields filled (seed fixed by the caller).
inline core::ParticleState make_state(std::size_t n, std::uint64_t seed, bool with_omega,
                                      bool with_le_shift) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::uniform_int_distribution<int> img(-1000, 1000);
  core::ParticleState s;
  s.time = 12.375 + u(rng);
  s.box.length = core::Vec3(10.0 + u(rng), 11.0 + u(rng), 12.0 + u(rng));
  s.box.shear_rate = 1.0;
  s.box.le_offset = 3.0 + u(rng);
  s.x.resize(n);
  s.v.resize(n);
  s.image.resize(n);
  s.species.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.x[i] = core::Vec3(u(rng), u(rng), u(rng)).cwiseProduct(s.box.length);
    s.v[i] = core::Vec3(u(rng), u(rng), u(rng)) * 3.0;
    s.image[i] = core::Int3(img(rng), img(rng), img(rng));
    s.species[i] = static_cast<std::uint8_t>(i % 2);
  }
  if (with_omega) {
    s.omega.resize(n);
    for (auto& w : s.omega) w = core::Vec3(u(rng), u(rng), u(rng)) * 7.0;
  }
  if (with_le_shift) {
    s.le_shift_x.resize(n);
    for (auto& d : s.le_shift_x) d = 100.0 * u(rng);
  }
  return s;
}

/// Bitwise equality of two doubles (distinguishes -0 from +0 and compares NaN payloads).
inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

inline bool same_bits(const core::Vec3& a, const core::Vec3& b) {
  return same_bits(a[0], b[0]) && same_bits(a[1], b[1]) && same_bits(a[2], b[2]);
}

inline bool same_bits(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!same_bits(a[i], b[i])) return false;
  }
  return true;
}

}  // namespace granular::io::test
