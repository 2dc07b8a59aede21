#pragma once
/// @file atomic_file.hpp
/// Atomic replacement of small output files (summary.json, checkpoints): the new contents go to
/// `path + ".tmp"` in the same directory, every write is checked, the file is flushed to disk
/// (fsync) and closed with a checked close, then renamed over `path` (POSIX rename is atomic) and
/// the directory entry is synced. A reader therefore sees either the complete previous file or
/// the complete new one, never a truncated file; after any failure the temporary file is removed
/// and the previous file at `path` is left untouched.
///
/// A process killed between creating and renaming the temporary file leaves `path + ".tmp"`
/// behind; remove_stale_temp_files() deletes such leftovers when the next run starts.
#include <cstddef>
#include <span>
#include <string>

namespace granular::io {

/// Writes `bytes` atomically to `path` (see the file comment). Throws std::system_error whose
/// message names the file (the temporary path for write, fsync and close failures) and whose
/// code carries errno, e.g. "write 'out/summary.json.tmp': No space left on device".
void write_file_atomically(const std::string& path, std::span<const std::byte> bytes);

/// The same replacement for a file that another library has written in full to
/// `tmp` = `path + ".tmp"` (an HDF5 file written in place): fsync, checked close, rename over
/// `path`, directory sync. On failure `tmp` is removed, `path` untouched; errors as above.
void commit_file_atomically(const std::string& tmp, const std::string& path);

/// Text form of write_file_atomically (the bytes of `text`, unchanged).
void write_text_file_atomically(const std::string& path, const std::string& text);

/// Deletes the temporary files write_file_atomically leaves behind when a process is killed:
/// regular files directly in `dir` named `<name>.tmp` where <name> has one of the extensions of
/// the project's outputs (.h5, .json, .csv, .txt, .toml), e.g. checkpoint.h5.tmp and
/// summary.json.tmp. Other files are left alone. A missing `dir` is not an error; a file that
/// cannot be removed throws std::system_error naming it.
void remove_stale_temp_files(const std::string& dir);

namespace detail {
/// Test hook: makes the `nth` (1-based) low-level write of write_file_atomically from now on
/// fail with errno `error`, once; nth = 0 disarms it. Lets the tests exercise the failure path
/// where a full file system cannot be arranged.
void fail_nth_write_for_testing(int nth, int error);
/// Test hook: makes the next fsync of a file (write_file_atomically, commit_file_atomically)
/// fail with errno `error`, once; 0 disarms it. A full disk often shows only there (delayed
/// allocation).
void fail_next_sync_for_testing(int error);
}  // namespace detail

}  // namespace granular::io
