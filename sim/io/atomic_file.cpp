/// @file atomic_file.cpp
#include "sim/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <filesystem>
#include <string_view>
#include <system_error>

namespace granular::io {
namespace {

/// Largest piece handed to one write(2): short enough that a failure is noticed early, long
/// enough that a checkpoint of 10^5 particles needs only a few calls.
constexpr std::size_t kWriteChunk = std::size_t{1} << 20;

std::atomic<int> g_fail_countdown{0};  // > 0: the write that brings it to 0 fails
std::atomic<int> g_fail_errno{0};
std::atomic<int> g_fail_sync_errno{0};  // != 0: the next fsync of a file fails with it, once

/// fsync(2) of a file, or the failure armed by the test hook.
int checked_fsync(int fd) {
  const int armed = g_fail_sync_errno.exchange(0);
  if (armed != 0) {
    errno = armed;
    return -1;
  }
  return ::fsync(fd);
}

[[noreturn]] void throw_errno(int err, const std::string& what, const std::string& path) {
  throw std::system_error(err, std::generic_category(), what + " '" + path + "'");
}

/// write(2), or the failure armed by the test hook.
ssize_t checked_write(int fd, const std::byte* data, std::size_t size) {
  if (g_fail_countdown.load() > 0 && g_fail_countdown.fetch_sub(1) == 1) {
    errno = g_fail_errno.load();
    return -1;
  }
  return ::write(fd, data, size);
}

/// Writes all of `bytes` to `fd`, retrying short writes and EINTR.
void write_all(int fd, std::span<const std::byte> bytes, const std::string& path) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const std::size_t want = std::min(kWriteChunk, bytes.size() - done);
    const ssize_t n = checked_write(fd, bytes.data() + done, want);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_errno(errno, "write", path);
    }
    if (n == 0) throw_errno(EIO, "write (no progress)", path);
    done += static_cast<std::size_t>(n);
  }
}

/// fsync of a directory, so that the rename survives a power loss.
void sync_directory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw_errno(errno, "open directory to sync", dir);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // Some file systems do not support fsync on directories; only real I/O errors count.
  if (rc != 0 && err != EINVAL && err != ENOTSUP) throw_errno(err, "fsync directory", dir);
}

constexpr std::array<std::string_view, 5> kOutputExtensions = {".h5", ".json", ".csv", ".txt",
                                                               ".toml"};


/// The second half of every atomic replacement: fsync and close `fd` (the open temporary file
/// `tmp`), rename it over `path`, sync the directory. Removes `tmp` on any failure.
void sync_and_rename(int fd, const std::string& tmp, const std::string& path) {
  if (checked_fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throw_errno(err, "fsync", tmp);
  }
  // close() may report a deferred write error (NFS, quota); the file is then not trustworthy.
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw_errno(err, "close", tmp);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw_errno(err, "cannot rename '" + tmp + "' to", path);
  }
  std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) parent = ".";
  sync_directory(parent.string());
}

}  // namespace

void write_file_atomically(const std::string& path, std::span<const std::byte> bytes) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw_errno(errno, "cannot create", tmp);
  try {
    write_all(fd, bytes, tmp);
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  sync_and_rename(fd, tmp, path);
}

void commit_file_atomically(const std::string& tmp, const std::string& path) {
  const int fd = ::open(tmp.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw_errno(err, "cannot open", tmp);
  }
  sync_and_rename(fd, tmp, path);
}

void write_text_file_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(path, std::as_bytes(std::span<const char>(text.data(), text.size())));
}

void remove_stale_temp_files(const std::string& dir) {
  std::error_code ec;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) {
    if (ec == std::errc::no_such_file_or_directory) return;
    throw std::system_error(ec, "cannot list output directory '" + dir + "'");
  }
  for (const auto& entry : it) {
    const std::filesystem::path& p = entry.path();
    if (p.extension() != ".tmp" || !entry.is_regular_file(ec)) continue;
    const std::string output_ext = p.stem().extension().string();
    if (std::find(kOutputExtensions.begin(), kOutputExtensions.end(), output_ext) ==
        kOutputExtensions.end()) {
      continue;
    }
    if (!std::filesystem::remove(p, ec) && ec) {
      throw std::system_error(ec, "cannot remove stale temporary file '" + p.string() + "'");
    }
  }
}

namespace detail {
void fail_nth_write_for_testing(int nth, int error) {
  g_fail_errno.store(error);
  g_fail_countdown.store(std::max(nth, 0));
}
void fail_next_sync_for_testing(int error) { g_fail_sync_errno.store(error); }
}  // namespace detail

}  // namespace granular::io
