#pragma once
/// @file hdf5.hpp
/// Small RAII layer over the HDF5 C API (1.10). The header exposes no HDF5 type: handles are
/// opaque int64 ids (hid_t is int64_t in HDF5 >= 1.10), so only sim/io/*.cpp include hdf5.h.
///
/// Scope: what the H5MD writer and the checkpoint need and nothing more. Files, groups and
/// datasets; scalar and 1-D attributes (fixed-length strings, variable-length strings, double,
/// int64, uint64); n-D datasets of double / int64 / int32 / uint8; extendible chunked datasets
/// (first dimension unlimited) with append and optional deflate; hard links.
///
/// Errors: every failing HDF5 call throws Hdf5Error whose message names the operation, the file,
/// the object path and the innermost messages of the HDF5 error stack (for a full disk: the
/// errno text "No space left on device"). HDF5's automatic error printing to stderr is switched
/// off for the duration of each call into this layer and restored afterwards, so the layer's
/// exception is the one report of an error. A checksum mismatch on read (Fletcher-32 of the data,
/// or the checksums of the file's metadata) throws the subclass Hdf5CorruptionError.
///
/// Write failures: after a low-level write to a file fails, the file is detached from the disk
/// (see hdf5.cpp): the exception reports the failure, every identifier can still be released
/// without error (no crash or "infinite loop closing library" at exit, which HDF5 1.10 produces
/// when a close fails), and any later write to that file throws Hdf5Error. A new file is first
/// created with a checked POSIX write, so a full disk is reported before HDF5 touches it.
///
/// Library shutdown: the layer replaces HDF5's exit handler by its own, which calls H5close and,
/// after corrupted metadata was read (HDF5 1.10 leaks internal blocks then and its shutdown
/// prints "infinite loop closing library"), discards HDF5's stderr output meanwhile.
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace granular::io::h5 {

/// Failure of an HDF5 operation (I/O error, missing object, wrong type or shape).
class Hdf5Error : public std::runtime_error {
 public:
  explicit Hdf5Error(const std::string& what, int os_error = 0)
      : std::runtime_error(what), os_error_(os_error) {}
  /// errno of the failed system call behind the error (a full disk: ENOSPC), or 0.
  [[nodiscard]] int os_error() const { return os_error_; }

 private:
  int os_error_ = 0;
};

/// Stored data or metadata whose checksum does not match on read: the file is corrupted.
class Hdf5CorruptionError : public Hdf5Error {
 public:
  using Hdf5Error::Hdf5Error;
};

/// Element types supported for datasets. The file type is the little-endian IEEE / two's
/// complement type of the same width, so values round-trip bit for bit.
enum class DType { kFloat64, kInt64, kInt32, kUInt8 };

/// The DType of element type T (double, int64, int32, uint8).
template <typename T>
constexpr DType dtype_of() {
  if constexpr (std::is_same_v<T, double>) {
    return DType::kFloat64;
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    return DType::kInt64;
  } else if constexpr (std::is_same_v<T, std::int32_t>) {
    return DType::kInt32;
  } else {
    static_assert(std::is_same_v<T, std::uint8_t>, "unsupported element type");
    return DType::kUInt8;
  }
}

/// Owning, move-only wrapper of one HDF5 identifier. Closes it (H5Fclose, H5Gclose, ...) on
/// destruction.
class Handle {
 public:
  enum class Kind { kFile, kGroup, kDataset };
  Handle() = default;
  Handle(std::int64_t id, Kind kind) : id_(id), kind_(kind) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept;
  Handle& operator=(Handle&& other) noexcept;
  ~Handle();

  [[nodiscard]] std::int64_t id() const { return id_; }
  [[nodiscard]] bool valid() const { return id_ >= 0; }
  /// Closes now; throws Hdf5Error if HDF5 reports a failure (the destructor swallows it).
  void close();

 private:
  std::int64_t id_ = -1;
  Kind kind_ = Kind::kGroup;
};

/// An object that carries attributes: a file (its root group), a group or a dataset.
class Object {
 public:
  Object() = default;
  Object(std::int64_t id, Handle::Kind kind) : handle_(id, kind) {}

  [[nodiscard]] std::int64_t id() const { return handle_.id(); }
  [[nodiscard]] bool valid() const { return handle_.valid(); }
  /// Absolute path of the object inside its file ("/" for a file), for messages.
  [[nodiscard]] std::string path() const;
  /// Name of the file holding this object.
  [[nodiscard]] std::string file_name() const;
  void close() { handle_.close(); }

  // ---- attributes (an existing attribute of the same name is replaced) ----
  /// Scalar fixed-length string (size max(len, 1), NUL padded). Text up to the first NUL.
  void set_attr(const std::string& name, const std::string& value) const;
  void set_attr(const std::string& name, const char* value) const {
    set_attr(name, std::string(value));
  }
  /// Scalar variable-length ASCII string (the H5MD units module asks for this form).
  void set_attr_vlen(const std::string& name, const std::string& value) const;
  void set_attr(const std::string& name, double value) const;
  void set_attr(const std::string& name, std::int64_t value) const;
  void set_attr(const std::string& name, std::uint64_t value) const;
  /// 1-D attributes.
  void set_attr(const std::string& name, std::span<const std::int64_t> values) const;
  void set_attr(const std::string& name, std::span<const double> values) const;
  void set_attr(const std::string& name, std::span<const std::string> values) const;

  [[nodiscard]] bool has_attr(const std::string& name) const;
  /// Reads a scalar string attribute, fixed-length or variable-length.
  [[nodiscard]] std::string attr_string(const std::string& name) const;
  [[nodiscard]] double attr_double(const std::string& name) const;
  [[nodiscard]] std::int64_t attr_int64(const std::string& name) const;
  [[nodiscard]] std::uint64_t attr_uint64(const std::string& name) const;
  [[nodiscard]] std::vector<std::int64_t> attr_int64_array(const std::string& name) const;
  [[nodiscard]] std::vector<double> attr_double_array(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> attr_string_array(const std::string& name) const;
  /// Number of elements and rank of an attribute (rank 0 for scalars).
  [[nodiscard]] std::vector<std::uint64_t> attr_shape(const std::string& name) const;

 private:
  Handle handle_;
};

/// Creation options of a dataset.
struct DatasetOptions {
  /// First dimension unlimited (the dataset grows with append). Requires chunking.
  bool extendible = false;
  /// Chunk shape. Empty: contiguous for fixed uncompressed datasets; otherwise whole rows of the
  /// trailing dimensions, as many rows as fit in about 16 KiB (at least one).
  std::vector<std::uint64_t> chunk;
  /// Deflate (gzip) level 1..9; 0 = no compression. Lossless, so exactness is kept.
  int deflate = 0;
  /// Fletcher-32 checksum of every chunk (implies chunking; without a chunk shape a fixed
  /// dataset gets chunks of about 1 MiB). Reading a chunk whose checksum does not match throws
  /// Hdf5CorruptionError. Datasets without elements stay contiguous: there is nothing to check.
  bool checksum = false;
};

class Dataset : public Object {
 public:
  Dataset() = default;
  explicit Dataset(std::int64_t id) : Object(id, Handle::Kind::kDataset) {}

  /// Current shape ({} for a scalar dataset).
  [[nodiscard]] std::vector<std::uint64_t> shape() const;
  /// Element type class of the stored data, as the closest DType (throws for other types).
  [[nodiscard]] DType dtype() const;

  /// Writes the whole dataset; data.size() must equal the product of shape().
  template <typename T>
  void write(std::span<const T> data) const;
  /// Reads the whole dataset converted to T (exact when the stored type is T).
  template <typename T>
  [[nodiscard]] std::vector<T> read() const;
  /// Extends an extendible dataset by data.size() / row_size rows along the first dimension and
  /// writes them (row_size = product of the other dimensions; data.size() must be a multiple).
  template <typename T>
  void append(std::span<const T> data) const;
  /// Reads one row (index along the first dimension).
  template <typename T>
  [[nodiscard]] std::vector<T> read_row(std::uint64_t row) const;
  /// Reads a scalar or 1-element string dataset (fixed-length or variable-length).
  [[nodiscard]] std::string read_string() const;
};

class Group : public Object {
 public:
  Group() = default;
  Group(std::int64_t id, Handle::Kind kind) : Object(id, kind) {}

  /// Creates a group (intermediate groups of a path "a/b/c" are created as needed).
  [[nodiscard]] Group create_group(const std::string& name) const;
  [[nodiscard]] Group open_group(const std::string& name) const;
  /// Opens the group if it exists, else creates it.
  [[nodiscard]] Group require_group(const std::string& name) const;
  /// True when a link of that name (or relative path) exists and resolves to an object.
  [[nodiscard]] bool exists(const std::string& name) const;
  /// Names of the direct members (groups, datasets), in name order.
  [[nodiscard]] std::vector<std::string> members() const;
  [[nodiscard]] bool is_group(const std::string& name) const;
  [[nodiscard]] bool is_dataset(const std::string& name) const;

  [[nodiscard]] Dataset create_dataset(const std::string& name, DType type,
                                       const std::vector<std::uint64_t>& shape,
                                       const DatasetOptions& options = {}) const;
  [[nodiscard]] Dataset open_dataset(const std::string& name) const;

  /// Creates and writes a dataset in one call (shape {data.size()} when omitted).
  template <typename T>
  Dataset write_dataset(const std::string& name, std::span<const T> data,
                        std::vector<std::uint64_t> shape = {},
                        const DatasetOptions& options = {}) const;
  /// Fixed-length string dataset (for texts too large for an attribute): scalar, or with
  /// `checksum` a one-element chunked dataset under Fletcher-32 (read_string reads both).
  Dataset write_string_dataset(const std::string& name, const std::string& text,
                               bool checksum = false) const;
  /// Scalar int64 / double dataset.
  Dataset write_scalar(const std::string& name, std::int64_t value) const;
  Dataset write_scalar(const std::string& name, double value) const;

  /// Hard link `new_name` (relative to this group) to the existing object at `target`
  /// (absolute, or relative to this group).
  void hard_link(const std::string& target, const std::string& new_name) const;
};

enum class FileMode { kReadOnly, kReadWrite };

/// Earliest HDF5 file-format version a new file may use. kV110: a chunked dataset of one chunk
/// needs no chunk index (single-chunk index); with kV18 each chunked dataset carries a B-tree
/// node of ~2 KiB. Both are read by HDF5 >= 1.10.
enum class FormatVersion { kV18, kV110 };

class File : public Group {
 public:
  File() = default;
  /// Creates (truncating) a file. Superblock version >= 2 (libver bounds v18..latest), as H5MD
  /// recommends.
  [[nodiscard]] static File create(const std::string& path,
                                  FormatVersion earliest = FormatVersion::kV18);
  /// Opens an existing file; throws Hdf5Error naming the path when it is missing or not HDF5.
  [[nodiscard]] static File open(const std::string& path, FileMode mode = FileMode::kReadOnly);
  /// Flushes all buffers of the file to the operating system.
  void flush() const;

 private:
  explicit File(std::int64_t id) : Group(id, Handle::Kind::kFile) {}
};

/// True when `path` exists and carries the HDF5 signature.
[[nodiscard]] bool is_hdf5(const std::string& path);

}  // namespace granular::io::h5
