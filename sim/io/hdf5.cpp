/// @file hdf5.cpp
/// The only translation units that include hdf5.h are in sim/io/.
#include "sim/io/hdf5.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <numeric>
#include <string_view>
#include <type_traits>
#include <utility>

namespace granular::io::h5 {
namespace {

static_assert(std::is_same_v<hid_t, std::int64_t>, "HDF5 >= 1.10 uses 64-bit identifiers");

/// Target size of one chunk of an extendible dataset when no chunk shape is given: small enough
/// that short series do not reserve much space, large enough that long series need few chunks.
constexpr std::uint64_t kTargetChunkBytes = 16 * 1024;
/// Chunk size of fixed datasets that are chunked only for their checksum: few chunks, so the
/// per-chunk index stays small, and a corrupted chunk still narrows the damage to 1 MiB.
constexpr std::uint64_t kFixedChunkBytes = 1024 * 1024;

/// Switches HDF5's automatic error printing off for one scope and restores the previous handler.
class ErrorGuard {
 public:
  ErrorGuard() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ErrorGuard(const ErrorGuard&) = delete;
  ErrorGuard& operator=(const ErrorGuard&) = delete;
  ~ErrorGuard() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// What the HDF5 error stack said: the innermost few messages and two classifications.
struct ErrorStack {
  std::string text;
  bool write_error = false;  ///< a low-level write to the file failed (disk full, EIO, ...)
  int os_error = 0;          ///< errno of that write, from the driver's message (0: unknown)
  bool corruption = false;   ///< a checksum (Fletcher-32 of data, or of metadata) did not match
};

bool mentions_checksum(const char* desc) {
  if (desc == nullptr) return false;
  std::string d(desc);
  std::transform(d.begin(), d.end(), d.begin(), [](unsigned char c) { return std::tolower(c); });
  return d.find("checksum") != std::string::npos;
}

herr_t collect_error(unsigned n, const H5E_error2_t* err, void* out) {
  auto& stack = *static_cast<ErrorStack*>(out);
  if (err->maj_num == H5E_IO && (err->min_num == H5E_WRITEERROR || err->min_num == H5E_SEEKERROR)) {
    stack.write_error = true;
    // The sec2 driver says "..., errno = 28, error message = 'No space left on device', ...".
    const char* at = err->desc != nullptr ? std::strstr(err->desc, "errno = ") : nullptr;
    if (at != nullptr && stack.os_error == 0) stack.os_error = std::atoi(at + 8);
  }
  if (mentions_checksum(err->desc)) stack.corruption = true;
  if (n < 3 && err->desc != nullptr) {  // the innermost few messages say what went wrong
    std::string& text = stack.text;
    if (!text.empty()) text += "; ";
    text += err->func_name != nullptr ? std::string(err->func_name) + ": " : std::string();
    text += err->desc;
  }
  return 0;
}

/// The current HDF5 error stack (innermost messages first); clears the stack.
ErrorStack take_error_stack() {
  ErrorStack stack;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_error, &stack);
  H5Eclear2(H5E_DEFAULT);
  if (stack.text.empty()) stack.text = "unknown HDF5 error";
  return stack;
}

std::string error_stack_text() { return take_error_stack().text; }

/// Temporary identifier (dataspace, datatype, property list, attribute) closed at scope exit.
class Temp {
 public:
  Temp(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  Temp(const Temp&) = delete;
  Temp& operator=(const Temp&) = delete;
  Temp(Temp&& other) noexcept : id_(std::exchange(other.id_, -1)), closer_(other.closer_) {}
  Temp& operator=(Temp&&) = delete;
  ~Temp() {
    if (id_ >= 0) closer_(id_);
  }
  [[nodiscard]] hid_t get() const { return id_; }
  [[nodiscard]] bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

std::string object_path(hid_t id) {
  const ssize_t n = H5Iget_name(id, nullptr, 0);
  if (n <= 0) return "<unnamed>";
  std::string name(static_cast<std::size_t>(n) + 1, '\0');
  H5Iget_name(id, name.data(), name.size());
  name.resize(static_cast<std::size_t>(n));
  return name;
}

std::string object_file(hid_t id) {
  const ssize_t n = H5Fget_name(id, nullptr, 0);
  if (n <= 0) return "<unknown file>";
  std::string name(static_cast<std::size_t>(n) + 1, '\0');
  H5Fget_name(id, name.data(), name.size());
  name.resize(static_cast<std::size_t>(n));
  return name;
}

/// "file:/path/name" for messages.
std::string where(hid_t loc, const std::string& name = "") {
  std::string p = object_path(loc);
  if (!name.empty()) p = (name.front() == '/') ? name : (p == "/" ? "/" + name : p + "/" + name);
  return object_file(loc) + ":" + p;
}

// ---- write failures ---------------------------------------------------------------------
//
// HDF5 1.10 cannot survive a failed H5Fclose: when the flush at close fails (disk full), the
// library frees the file structure but keeps its identifier, and library shutdown at exit then
// dereferences the freed structure (segfault in H5F__close_cb) or gives up with "infinite loop
// closing library". Once a write to a file has failed the file is incomplete anyway, so the
// layer detaches it from the disk: the POSIX descriptor of the sec2 driver is replaced (dup2) by
// an anonymous in-memory file, every later flush and the final close succeed there, and all
// identifiers are released normally. Every later write through this layer to a detached file
// throws, so nothing is reported as written that is not on disk.

constexpr const char* kDetachedName = "granular-detached-hdf5";

/// Descriptor of the sec2 driver of the file holding `loc`, or -1 (other drivers, errors).
int posix_descriptor(hid_t loc) {
  const hid_t file = H5Iget_file_id(loc);
  if (file < 0) {
    H5Eclear2(H5E_DEFAULT);
    return -1;
  }
  int fd = -1;
  const hid_t fapl = H5Fget_access_plist(file);
  if (fapl >= 0) {
    void* handle = nullptr;
    if (H5Pget_driver(fapl) == H5FD_SEC2 && H5Fget_vfd_handle(file, fapl, &handle) >= 0 &&
        handle != nullptr) {
      fd = *static_cast<int*>(handle);
    }
    H5Pclose(fapl);
  }
  H5Fclose(file);  // releases the extra reference only
  H5Eclear2(H5E_DEFAULT);
  return fd;
}

/// True when the file holding `loc` was detached after a write failure.
bool is_detached(hid_t loc) {
  const int fd = posix_descriptor(loc);
  if (fd < 0) return false;
  std::array<char, 256> target{};
  const std::string link = "/proc/self/fd/" + std::to_string(fd);
  const ssize_t n = ::readlink(link.c_str(), target.data(), target.size() - 1);
  return n > 0 &&
         std::string_view(target.data(), static_cast<std::size_t>(n)).find(kDetachedName) !=
             std::string_view::npos;
}

/// Points the file holding `loc` at an anonymous in-memory file (see above).
void detach_file(hid_t loc) {
  const int fd = posix_descriptor(loc);
  if (fd < 0) return;
  const int mem = ::memfd_create(kDetachedName, MFD_CLOEXEC);
  if (mem < 0) return;  // the close may then fail as before; nothing better is possible
  ::dup2(mem, fd);
  ::close(mem);
}

// ---- library shutdown ---------------------------------------------------------------------
//
// HDF5 1.10 also leaks internal blocks when it fails to load corrupted metadata; its shutdown
// at exit then cannot finish and prints "infinite loop closing library" to stderr, after the
// layer has already reported the corruption. The layer therefore runs the shutdown itself:
// HDF5's own exit handler is switched off before the library initialises, and the layer's
// handler calls H5close, with stderr discarded for the duration when corruption was seen (the
// teardown then frees what it can and its complaint about the rest is noise). Every identifier
// is released by its owner before exit either way.

std::atomic<bool> g_library_damaged{false};

void shut_down_library() {
  if (!g_library_damaged.load()) {
    H5close();
    return;
  }
  std::fflush(stderr);
  const int saved = ::dup(STDERR_FILENO);
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (saved >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
  H5close();
  std::fflush(stderr);
  if (saved >= 0 && null >= 0) ::dup2(saved, STDERR_FILENO);
  if (null >= 0) ::close(null);
  if (saved >= 0) ::close(saved);
}

/// Runs before main (static initialisation of this translation unit), hence before any HDF5
/// call. Should the library already be initialised, H5dont_atexit fails and HDF5 keeps its own
/// handler; H5close from ours is then a no-op.
const bool g_shutdown_registered = [] {
  H5dont_atexit();
  return std::atexit(shut_down_library) == 0;
}();

// Every HDF5 API call clears the error stack on entry, so the stack text is taken before the
// location is formatted (which calls H5Iget_name / H5Fget_name).
[[noreturn]] void raise(const ErrorStack& stack, const std::string& message) {
  if (stack.corruption) {
    g_library_damaged.store(true);
    throw Hdf5CorruptionError(message + " (checksum mismatch: the stored data are corrupted)");
  }
  throw Hdf5Error(message, stack.os_error);
}

[[noreturn]] void fail_path(const std::string& what, const std::string& path) {
  const ErrorStack stack = take_error_stack();
  raise(stack, what + " '" + path + "': " + stack.text);
}

/// Message tail for a write failure: the file on disk is incomplete from now on.
std::string after_write_failure(hid_t loc, const ErrorStack& stack) {
  if (!stack.write_error) return "";
  detach_file(loc);
  return " (the file is incomplete; it accepts no further writes)";
}

[[noreturn]] void fail(const std::string& what, hid_t loc, const std::string& name = "") {
  const ErrorStack stack = take_error_stack();
  const std::string tail = after_write_failure(loc, stack);
  raise(stack, what + " '" + where(loc, name) + "': " + stack.text + tail);
}

[[noreturn]] void fail_attr(const std::string& what, hid_t loc, const std::string& name) {
  const ErrorStack stack = take_error_stack();
  const std::string tail = after_write_failure(loc, stack);
  raise(stack, what + " '" + where(loc) + "@" + name + "': " + stack.text + tail);
}

/// Throws when the file holding `loc` was detached by an earlier write failure.
void require_writable(hid_t loc, const std::string& name = "") {
  if (is_detached(loc)) {
    throw Hdf5Error("cannot write '" + where(loc, name) +
                    "': an earlier write to this file failed and the file is incomplete");
  }
}

template <typename T>
hid_t native_type() {
  if constexpr (std::is_same_v<T, double>) {
    return H5T_NATIVE_DOUBLE;
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    return H5T_NATIVE_INT64;
  } else if constexpr (std::is_same_v<T, std::int32_t>) {
    return H5T_NATIVE_INT32;
  } else {
    static_assert(std::is_same_v<T, std::uint8_t>, "unsupported element type");
    return H5T_NATIVE_UINT8;
  }
}


hid_t file_type(DType t) {
  switch (t) {
    case DType::kFloat64:
      return H5T_IEEE_F64LE;
    case DType::kInt64:
      return H5T_STD_I64LE;
    case DType::kInt32:
      return H5T_STD_I32LE;
    case DType::kUInt8:
      return H5T_STD_U8LE;
  }
  return H5T_IEEE_F64LE;
}

std::uint64_t element_size(DType t) {
  switch (t) {
    case DType::kFloat64:
    case DType::kInt64:
      return 8;
    case DType::kInt32:
      return 4;
    case DType::kUInt8:
      return 1;
  }
  return 8;
}

std::uint64_t product(const std::vector<hsize_t>& dims, std::size_t from = 0) {
  std::uint64_t n = 1;
  for (std::size_t i = from; i < dims.size(); ++i) n *= dims[i];
  return n;
}

std::vector<hsize_t> space_dims(hid_t space) {
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) throw Hdf5Error("cannot query dataspace rank: " + error_stack_text());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

/// Fixed-length C string type of `size` bytes (>= 1), NUL padded.
Temp fixed_string_type(std::size_t size) {
  Temp t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), std::max<std::size_t>(size, 1));
  H5Tset_strpad(t.get(), H5T_STR_NULLPAD);
  H5Tset_cset(t.get(), H5T_CSET_ASCII);
  return t;
}

Temp vlen_string_type() {
  Temp t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_ASCII);
  return t;
}

/// Text of a fixed-length buffer up to the first NUL.
std::string trim_nul(const char* p, std::size_t n) {
  const auto* end = static_cast<const char*>(std::memchr(p, '\0', n));
  return std::string(p, end != nullptr ? static_cast<std::size_t>(end - p) : n);
}

/// Reads `count` strings from an attribute or dataset whose stored type is `stored`.
/// `reader(memtype, buffer)` performs the H5Aread / H5Dread.
std::vector<std::string> read_strings(hid_t stored, hid_t space, std::size_t count,
                                      const std::function<herr_t(hid_t, void*)>& reader,
                                      const std::string& at) {
  if (H5Tget_class(stored) != H5T_STRING) throw Hdf5Error("not a string: '" + at + "'");
  std::vector<std::string> out;
  out.reserve(count);
  if (H5Tis_variable_str(stored) > 0) {
    const Temp mem = vlen_string_type();
    std::vector<char*> buf(count, nullptr);
    if (count > 0 && reader(mem.get(), buf.data()) < 0) fail_path("cannot read strings", at);
    for (char* s : buf) out.emplace_back(s != nullptr ? s : "");
    if (count > 0) H5Dvlen_reclaim(mem.get(), space, H5P_DEFAULT, buf.data());
  } else {
    const std::size_t size = H5Tget_size(stored);
    const Temp mem = fixed_string_type(size);
    std::vector<char> buf(size * count, '\0');
    if (count > 0 && reader(mem.get(), buf.data()) < 0) fail_path("cannot read strings", at);
    for (std::size_t i = 0; i < count; ++i) out.push_back(trim_nul(buf.data() + i * size, size));
  }
  return out;
}

// ---- attribute plumbing -----------------------------------------------------------------

void write_attr(hid_t loc, const std::string& name, hid_t ftype, hid_t mtype,
                const std::vector<hsize_t>& dims, const void* data) {
  require_writable(loc);
  if (H5Aexists(loc, name.c_str()) > 0 && H5Adelete(loc, name.c_str()) < 0) {
    fail_attr("cannot replace attribute", loc, name);
  }
  const Temp space(dims.empty()
                       ? H5Screate(H5S_SCALAR)
                       : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                   H5Sclose);
  if (!space.ok()) fail_attr("cannot create dataspace for attribute", loc, name);
  const Temp attr(H5Acreate2(loc, name.c_str(), ftype, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                  H5Aclose);
  if (!attr.ok()) fail_attr("cannot create attribute", loc, name);
  if (product(dims) > 0 && H5Awrite(attr.get(), mtype, data) < 0) {
    fail_attr("cannot write attribute", loc, name);
  }
}

Temp open_attr(hid_t loc, const std::string& name) {
  if (H5Aexists(loc, name.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Hdf5Error("missing attribute '" + where(loc) + "@" + name + "'");
  }
  Temp attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) fail_attr("cannot open attribute", loc, name);
  return attr;
}

template <typename T>
std::vector<T> read_attr_numbers(hid_t loc, const std::string& name) {
  const Temp attr = open_attr(loc, name);
  const Temp type(H5Aget_type(attr.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) {
    throw Hdf5Error("attribute '" + where(loc) + "@" + name + "' is not numeric");
  }
  const Temp space(H5Aget_space(attr.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<T> out(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (!out.empty() && H5Aread(attr.get(), native_type<T>(), out.data()) < 0) {
    fail_attr("cannot read attribute", loc, name);
  }
  return out;
}

template <typename T>
T read_attr_scalar(hid_t loc, const std::string& name) {
  const auto v = read_attr_numbers<T>(loc, name);
  if (v.size() != 1) {
    throw Hdf5Error("attribute '" + where(loc) + "@" + name + "' has " + std::to_string(v.size()) +
                    " elements, expected 1");
  }
  return v.front();
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '/') {
      if (!cur.empty()) parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  return parts;
}

}  // namespace

// ---- Handle -------------------------------------------------------------------------------

Handle::Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)), kind_(other.kind_) {}

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    try {
      close();
    } catch (const Hdf5Error&) {  // NOLINT(bugprone-empty-catch): move must not throw
    }
    id_ = std::exchange(other.id_, -1);
    kind_ = other.kind_;
  }
  return *this;
}

Handle::~Handle() {
  try {
    close();
  } catch (const Hdf5Error&) {  // NOLINT(bugprone-empty-catch): destructors must not throw
  }
}

void Handle::close() {
  if (id_ < 0) return;
  const ErrorGuard guard;
  const hid_t id = std::exchange(id_, -1);
  // Flush before closing: a write failure then happens here, where the file can still be
  // detached (see detach_file), and never inside the close, which HDF5 1.10 cannot recover from.
  std::string flush_error;
  int flush_os_error = 0;
  const herr_t flushed = kind_ == Kind::kFile      ? H5Fflush(id, H5F_SCOPE_LOCAL)
                         : kind_ == Kind::kDataset ? H5Dflush(id)
                                                   : herr_t{0};
  if (flushed < 0) {
    const ErrorStack stack = take_error_stack();
    if (stack.write_error) detach_file(id);
    flush_os_error = stack.os_error;
    flush_error = "cannot flush '" + where(id) + "' before closing it: " + stack.text;
  }
  herr_t status = 0;
  switch (kind_) {
    case Kind::kFile:
      status = H5Fclose(id);
      break;
    case Kind::kGroup:
      status = H5Gclose(id);
      break;
    case Kind::kDataset:
      status = H5Dclose(id);
      break;
  }
  if (status < 0) throw Hdf5Error("cannot close HDF5 object: " + error_stack_text());
  if (!flush_error.empty()) throw Hdf5Error(flush_error, flush_os_error);
}

// ---- Object: attributes ---------------------------------------------------------------------

std::string Object::path() const {
  const ErrorGuard guard;
  return object_path(id());
}

std::string Object::file_name() const {
  const ErrorGuard guard;
  return object_file(id());
}

void Object::set_attr(const std::string& name, const std::string& value) const {
  const ErrorGuard guard;
  const Temp type = fixed_string_type(value.size());
  std::vector<char> buf(std::max<std::size_t>(value.size(), 1), '\0');
  std::copy(value.begin(), value.end(), buf.begin());
  write_attr(id(), name, type.get(), type.get(), {}, buf.data());
}

void Object::set_attr_vlen(const std::string& name, const std::string& value) const {
  const ErrorGuard guard;
  const Temp type = vlen_string_type();
  const char* p = value.c_str();
  write_attr(id(), name, type.get(), type.get(), {}, static_cast<const void*>(&p));
}

void Object::set_attr(const std::string& name, double value) const {
  const ErrorGuard guard;
  write_attr(id(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, &value);
}

void Object::set_attr(const std::string& name, std::int64_t value) const {
  const ErrorGuard guard;
  write_attr(id(), name, H5T_STD_I64LE, H5T_NATIVE_INT64, {}, &value);
}

void Object::set_attr(const std::string& name, std::uint64_t value) const {
  const ErrorGuard guard;
  write_attr(id(), name, H5T_STD_U64LE, H5T_NATIVE_UINT64, {}, &value);
}

void Object::set_attr(const std::string& name, std::span<const std::int64_t> values) const {
  const ErrorGuard guard;
  write_attr(id(), name, H5T_STD_I64LE, H5T_NATIVE_INT64, {values.size()}, values.data());
}

void Object::set_attr(const std::string& name, std::span<const double> values) const {
  const ErrorGuard guard;
  write_attr(id(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {values.size()}, values.data());
}

void Object::set_attr(const std::string& name, std::span<const std::string> values) const {
  const ErrorGuard guard;
  std::size_t size = 1;
  for (const auto& s : values) size = std::max(size, s.size());
  const Temp type = fixed_string_type(size);
  std::vector<char> buf(size * values.size(), '\0');
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::copy(values[i].begin(), values[i].end(),
              buf.begin() + static_cast<std::ptrdiff_t>(i * size));
  }
  write_attr(id(), name, type.get(), type.get(), {values.size()}, buf.data());
}

bool Object::has_attr(const std::string& name) const {
  const ErrorGuard guard;
  const htri_t r = H5Aexists(id(), name.c_str());
  if (r < 0) fail_attr("cannot query attribute", id(), name);
  return r > 0;
}

std::vector<std::string> Object::attr_string_array(const std::string& name) const {
  const ErrorGuard guard;
  const Temp attr = open_attr(id(), name);
  const Temp type(H5Aget_type(attr.get()), H5Tclose);
  const Temp space(H5Aget_space(attr.get()), H5Sclose);
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  const hid_t a = attr.get();
  return read_strings(
      type.get(), space.get(), n, [a](hid_t mem, void* buf) { return H5Aread(a, mem, buf); },
      where(id()) + "@" + name);
}

std::string Object::attr_string(const std::string& name) const {
  const auto v = attr_string_array(name);
  if (v.size() != 1) {
    throw Hdf5Error("attribute '" + where(id()) + "@" + name + "' is not a scalar string");
  }
  return v.front();
}

double Object::attr_double(const std::string& name) const {
  const ErrorGuard guard;
  return read_attr_scalar<double>(id(), name);
}

std::int64_t Object::attr_int64(const std::string& name) const {
  const ErrorGuard guard;
  return read_attr_scalar<std::int64_t>(id(), name);
}

std::uint64_t Object::attr_uint64(const std::string& name) const {
  const ErrorGuard guard;
  const Temp attr = open_attr(id(), name);
  std::uint64_t v = 0;
  const Temp space(H5Aget_space(attr.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1 ||
      H5Aread(attr.get(), H5T_NATIVE_UINT64, &v) < 0) {
    fail_attr("cannot read uint64 attribute", id(), name);
  }
  return v;
}

std::vector<std::int64_t> Object::attr_int64_array(const std::string& name) const {
  const ErrorGuard guard;
  return read_attr_numbers<std::int64_t>(id(), name);
}

std::vector<double> Object::attr_double_array(const std::string& name) const {
  const ErrorGuard guard;
  return read_attr_numbers<double>(id(), name);
}

std::vector<std::uint64_t> Object::attr_shape(const std::string& name) const {
  const ErrorGuard guard;
  const Temp attr = open_attr(id(), name);
  const Temp space(H5Aget_space(attr.get()), H5Sclose);
  const auto dims = space_dims(space.get());
  return {dims.begin(), dims.end()};
}

// ---- Dataset ------------------------------------------------------------------------------

std::vector<std::uint64_t> Dataset::shape() const {
  const ErrorGuard guard;
  const Temp space(H5Dget_space(id()), H5Sclose);
  if (!space.ok()) fail("cannot get dataspace of", id());
  const auto dims = space_dims(space.get());
  return {dims.begin(), dims.end()};
}

DType Dataset::dtype() const {
  const ErrorGuard guard;
  const Temp type(H5Dget_type(id()), H5Tclose);
  if (!type.ok()) fail("cannot get type of", id());
  const H5T_class_t cls = H5Tget_class(type.get());
  const std::size_t size = H5Tget_size(type.get());
  if (cls == H5T_FLOAT && size == 8) return DType::kFloat64;
  if (cls == H5T_INTEGER) {
    const bool is_signed = H5Tget_sign(type.get()) == H5T_SGN_2;
    if (is_signed && size == 8) return DType::kInt64;
    if (is_signed && size == 4) return DType::kInt32;
    if (!is_signed && size == 1) return DType::kUInt8;
  }
  throw Hdf5Error("dataset '" + where(id()) + "' has an unsupported element type");
}

template <typename T>
void Dataset::write(std::span<const T> data) const {
  const ErrorGuard guard;
  require_writable(id());
  const Temp space(H5Dget_space(id()), H5Sclose);
  const auto dims = space_dims(space.get());
  if (product(dims) != data.size()) {
    throw Hdf5Error("write to '" + where(id()) + "': " + std::to_string(data.size()) +
                    " values for a dataset of " + std::to_string(product(dims)));
  }
  if (data.empty()) return;
  if (H5Dwrite(id(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0) {
    fail("cannot write dataset", id());
  }
}

template <typename T>
std::vector<T> Dataset::read() const {
  const ErrorGuard guard;
  const Temp space(H5Dget_space(id()), H5Sclose);
  if (!space.ok()) fail("cannot get dataspace of", id());
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<T> out(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (!out.empty() &&
      H5Dread(id(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
    fail("cannot read dataset", id());
  }
  return out;
}

template <typename T>
void Dataset::append(std::span<const T> data) const {
  const ErrorGuard guard;
  require_writable(id());
  auto dims = [&] {
    const Temp space(H5Dget_space(id()), H5Sclose);
    return space_dims(space.get());
  }();
  if (dims.empty()) throw Hdf5Error("append to scalar dataset '" + where(id()) + "'");
  const std::uint64_t row = product(dims, 1);
  if (row == 0 || data.size() % row != 0) {
    throw Hdf5Error("append to '" + where(id()) + "': " + std::to_string(data.size()) +
                    " values are not whole rows of " + std::to_string(row));
  }
  const hsize_t rows = data.size() / row;
  if (rows == 0) return;
  const hsize_t old_rows = dims[0];
  dims[0] += rows;
  if (H5Dset_extent(id(), dims.data()) < 0) fail("cannot extend dataset", id());
  const Temp fspace(H5Dget_space(id()), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0);
  std::vector<hsize_t> count = dims;
  start[0] = old_rows;
  count[0] = rows;
  if (H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                          nullptr) < 0) {
    fail("cannot select rows of", id());
  }
  const Temp mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                    H5Sclose);
  if (H5Dwrite(id(), native_type<T>(), mspace.get(), fspace.get(), H5P_DEFAULT, data.data()) < 0) {
    fail("cannot append to dataset", id());
  }
}

template <typename T>
std::vector<T> Dataset::read_row(std::uint64_t row) const {
  const ErrorGuard guard;
  const Temp fspace(H5Dget_space(id()), H5Sclose);
  const auto dims = space_dims(fspace.get());
  if (dims.empty() || row >= dims[0]) {
    throw Hdf5Error("row " + std::to_string(row) + " out of range in '" + where(id()) + "'");
  }
  std::vector<hsize_t> start(dims.size(), 0);
  std::vector<hsize_t> count = dims;
  start[0] = row;
  count[0] = 1;
  H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  const Temp mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                    H5Sclose);
  std::vector<T> out(product(count));
  if (!out.empty() &&
      H5Dread(id(), native_type<T>(), mspace.get(), fspace.get(), H5P_DEFAULT, out.data()) < 0) {
    fail("cannot read row of", id());
  }
  return out;
}

std::string Dataset::read_string() const {
  const ErrorGuard guard;
  const Temp type(H5Dget_type(id()), H5Tclose);
  const Temp space(H5Dget_space(id()), H5Sclose);
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  if (n != 1) throw Hdf5Error("dataset '" + where(id()) + "' is not a scalar string");
  const hid_t d = id();
  return read_strings(
             type.get(), space.get(), n,
             [d](hid_t mem, void* buf) {
               return H5Dread(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
             },
             where(id()))
      .front();
}

template void Dataset::write<double>(std::span<const double>) const;
template void Dataset::write<std::int64_t>(std::span<const std::int64_t>) const;
template void Dataset::write<std::int32_t>(std::span<const std::int32_t>) const;
template void Dataset::write<std::uint8_t>(std::span<const std::uint8_t>) const;
template std::vector<double> Dataset::read<double>() const;
template std::vector<std::int64_t> Dataset::read<std::int64_t>() const;
template std::vector<std::int32_t> Dataset::read<std::int32_t>() const;
template std::vector<std::uint8_t> Dataset::read<std::uint8_t>() const;
template void Dataset::append<double>(std::span<const double>) const;
template void Dataset::append<std::int64_t>(std::span<const std::int64_t>) const;
template void Dataset::append<std::int32_t>(std::span<const std::int32_t>) const;
template void Dataset::append<std::uint8_t>(std::span<const std::uint8_t>) const;
template std::vector<double> Dataset::read_row<double>(std::uint64_t) const;
template std::vector<std::int64_t> Dataset::read_row<std::int64_t>(std::uint64_t) const;
template std::vector<std::int32_t> Dataset::read_row<std::int32_t>(std::uint64_t) const;
template std::vector<std::uint8_t> Dataset::read_row<std::uint8_t>(std::uint64_t) const;

// ---- Group --------------------------------------------------------------------------------

Group Group::create_group(const std::string& name) const {
  const ErrorGuard guard;
  require_writable(id(), name);
  const Temp lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  const hid_t g = H5Gcreate2(id(), name.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) fail("cannot create group", id(), name);
  return {g, Handle::Kind::kGroup};
}

Group Group::open_group(const std::string& name) const {
  if (!exists(name)) throw Hdf5Error("missing group '" + where(id(), name) + "'");
  const ErrorGuard guard;
  const hid_t g = H5Gopen2(id(), name.c_str(), H5P_DEFAULT);
  if (g < 0) fail("cannot open group", id(), name);
  return {g, Handle::Kind::kGroup};
}

Group Group::require_group(const std::string& name) const {
  return exists(name) ? open_group(name) : create_group(name);
}

bool Group::exists(const std::string& name) const {
  const ErrorGuard guard;
  std::string prefix = (!name.empty() && name.front() == '/') ? "/" : "";
  const auto parts = split_path(name);
  if (parts.empty()) return true;  // "" or "/" is this group / the root
  for (const auto& part : parts) {
    prefix += (prefix.empty() || prefix.back() == '/') ? part : "/" + part;
    const htri_t link = H5Lexists(id(), prefix.c_str(), H5P_DEFAULT);
    if (link < 0) {
      // Not an absent link but a failure (e.g. corrupted metadata): reported, never "missing".
      const ErrorStack stack = take_error_stack();
      if (stack.corruption)
        raise(stack, "cannot look up '" + where(id(), name) + "': " + stack.text);
      return false;
    }
    if (link == 0) return false;
  }
  const htri_t obj = H5Oexists_by_name(id(), name.c_str(), H5P_DEFAULT);
  H5Eclear2(H5E_DEFAULT);
  return obj > 0;
}

namespace {
herr_t collect_member(hid_t /*group*/, const char* name, const H5L_info_t* /*info*/, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

H5I_type_t type_of_member(hid_t loc, const std::string& name) {
  const hid_t obj = H5Oopen(loc, name.c_str(), H5P_DEFAULT);
  if (obj < 0) {
    const ErrorStack stack = take_error_stack();
    if (stack.corruption) raise(stack, "cannot open '" + where(loc, name) + "': " + stack.text);
    return H5I_BADID;
  }
  const H5I_type_t t = H5Iget_type(obj);
  H5Oclose(obj);
  return t;
}
}  // namespace

std::vector<std::string> Group::members() const {
  const ErrorGuard guard;
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Literate(id(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_member, &names) < 0) {
    fail("cannot list members of", id());
  }
  return names;
}

bool Group::is_group(const std::string& name) const {
  if (!exists(name)) return false;
  const ErrorGuard guard;
  return type_of_member(id(), name) == H5I_GROUP;
}

bool Group::is_dataset(const std::string& name) const {
  if (!exists(name)) return false;
  const ErrorGuard guard;
  return type_of_member(id(), name) == H5I_DATASET;
}

Dataset Group::create_dataset(const std::string& name, DType type,
                              const std::vector<std::uint64_t>& shape,
                              const DatasetOptions& options) const {
  const ErrorGuard guard;
  require_writable(id(), name);
  const std::vector<hsize_t> dims(shape.begin(), shape.end());
  std::vector<hsize_t> maxdims = dims;
  if (options.extendible) {
    if (dims.empty())
      throw Hdf5Error("extendible dataset '" + where(id(), name) + "' needs rank >= 1");
    maxdims[0] = H5S_UNLIMITED;
  }
  const Temp space(
      dims.empty() ? H5Screate(H5S_SCALAR)
                   : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()),
      H5Sclose);
  if (!space.ok()) fail("cannot create dataspace for", id(), name);
  const Temp dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  std::vector<hsize_t> chunk(options.chunk.begin(), options.chunk.end());
  // A fixed dataset without elements cannot be chunked (chunks must fit in the maximum shape),
  // and has nothing to checksum.
  const bool checksum = options.checksum && (options.extendible || product(dims) > 0);
  if (chunk.empty() && (options.extendible || options.deflate > 0 || checksum) && !dims.empty()) {
    chunk = dims;
    for (auto& c : chunk) c = std::max<hsize_t>(c, 1);
    const std::uint64_t row_bytes = product(chunk, 1) * element_size(type);
    const std::uint64_t target =
        (options.extendible || options.deflate > 0) ? kTargetChunkBytes : kFixedChunkBytes;
    chunk[0] = std::max<hsize_t>(1, target / std::max<std::uint64_t>(row_bytes, 1));
    if (!options.extendible) chunk[0] = std::min<hsize_t>(chunk[0], std::max<hsize_t>(dims[0], 1));
  }
  if (!chunk.empty()) {
    if (chunk.size() != dims.size()) {
      throw Hdf5Error("chunk rank differs from dataset rank for '" + where(id(), name) + "'");
    }
    if (H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0) {
      fail("cannot set chunking for", id(), name);
    }
  }
  if (options.deflate > 0 &&
      H5Pset_deflate(dcpl.get(), static_cast<unsigned>(options.deflate)) < 0) {
    fail("cannot set deflate for", id(), name);
  }
  if (checksum && (dims.empty() || H5Pset_fletcher32(dcpl.get()) < 0)) {
    fail("cannot set the Fletcher-32 checksum for", id(), name);
  }
  const Temp lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  const hid_t d = H5Dcreate2(id(), name.c_str(), file_type(type), space.get(), lcpl.get(),
                             dcpl.get(), H5P_DEFAULT);
  if (d < 0) fail("cannot create dataset", id(), name);
  return Dataset(d);
}

Dataset Group::open_dataset(const std::string& name) const {
  if (!exists(name)) throw Hdf5Error("missing dataset '" + where(id(), name) + "'");
  const ErrorGuard guard;
  const hid_t d = H5Dopen2(id(), name.c_str(), H5P_DEFAULT);
  if (d < 0) fail("cannot open dataset", id(), name);
  return Dataset(d);
}

template <typename T>
Dataset Group::write_dataset(const std::string& name, std::span<const T> data,
                             std::vector<std::uint64_t> shape,
                             const DatasetOptions& options) const {
  if (shape.empty()) shape = {data.size()};
  Dataset d = create_dataset(name, dtype_of<T>(), shape, options);
  d.write(data);
  return d;
}

template Dataset Group::write_dataset<double>(const std::string&, std::span<const double>,
                                              std::vector<std::uint64_t>,
                                              const DatasetOptions&) const;
template Dataset Group::write_dataset<std::int64_t>(const std::string&,
                                                    std::span<const std::int64_t>,
                                                    std::vector<std::uint64_t>,
                                                    const DatasetOptions&) const;
template Dataset Group::write_dataset<std::int32_t>(const std::string&,
                                                    std::span<const std::int32_t>,
                                                    std::vector<std::uint64_t>,
                                                    const DatasetOptions&) const;
template Dataset Group::write_dataset<std::uint8_t>(const std::string&,
                                                    std::span<const std::uint8_t>,
                                                    std::vector<std::uint64_t>,
                                                    const DatasetOptions&) const;

Dataset Group::write_string_dataset(const std::string& name, const std::string& text,
                                    bool checksum) const {
  const ErrorGuard guard;
  require_writable(id(), name);
  const Temp type = fixed_string_type(text.size());
  const hsize_t one = 1;
  const Temp space(checksum ? H5Screate_simple(1, &one, nullptr) : H5Screate(H5S_SCALAR), H5Sclose);
  const Temp dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (checksum && (H5Pset_chunk(dcpl.get(), 1, &one) < 0 || H5Pset_fletcher32(dcpl.get()) < 0)) {
    fail("cannot set the Fletcher-32 checksum for", id(), name);
  }
  const Temp lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  const hid_t d =
      H5Dcreate2(id(), name.c_str(), type.get(), space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT);
  if (d < 0) fail("cannot create dataset", id(), name);
  Dataset ds(d);
  std::vector<char> buf(std::max<std::size_t>(text.size(), 1), '\0');
  std::copy(text.begin(), text.end(), buf.begin());
  if (H5Dwrite(d, type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0) {
    fail("cannot write dataset", id(), name);
  }
  return ds;
}

Dataset Group::write_scalar(const std::string& name, std::int64_t value) const {
  Dataset d = create_dataset(name, DType::kInt64, {});
  d.write(std::span<const std::int64_t>(&value, 1));
  return d;
}

Dataset Group::write_scalar(const std::string& name, double value) const {
  Dataset d = create_dataset(name, DType::kFloat64, {});
  d.write(std::span<const double>(&value, 1));
  return d;
}

void Group::hard_link(const std::string& target, const std::string& new_name) const {
  const ErrorGuard guard;
  require_writable(id(), new_name);
  if (H5Lcreate_hard(id(), target.c_str(), id(), new_name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0) {
    fail("cannot hard-link " + target + " as", id(), new_name);
  }
}

// ---- File ---------------------------------------------------------------------------------

namespace {
/// Bytes written to a new file before HDF5 creates it: more than HDF5's first write (superblock
/// and root group, about 1 KiB).
constexpr std::size_t kCreateProbeBytes = 8192;

/// Creates (truncates) `path` and writes kCreateProbeBytes to it with checked POSIX calls. HDF5
/// 1.10 leaks internal state when the first write of H5Fcreate fails (library shutdown then
/// prints "infinite loop closing library"), so a full disk or a missing directory is reported
/// here, before HDF5 touches the file; H5Fcreate then truncates the file and reuses the space.
void probe_new_file(const std::string& path) {
  const auto error = [&](int err) {
    return Hdf5Error("cannot create HDF5 file '" + path + "': " + std::strerror(err), err);
  };
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw error(errno);
  const std::array<char, kCreateProbeBytes> zeros{};
  std::size_t done = 0;
  while (done < zeros.size()) {
    const ssize_t n = ::write(fd, zeros.data() + done, zeros.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      ::unlink(path.c_str());
      throw error(err);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(path.c_str());
    throw error(err);
  }
}
}  // namespace

File File::create(const std::string& path, FormatVersion earliest) {
  probe_new_file(path);
  const ErrorGuard guard;
  const Temp fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_libver_bounds(fapl.get(),
                       earliest == FormatVersion::kV110 ? H5F_LIBVER_V110 : H5F_LIBVER_V18,
                       H5F_LIBVER_LATEST);
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
  if (f < 0) fail_path("cannot create HDF5 file", path);
  return File(f);
}

File File::open(const std::string& path, FileMode mode) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Hdf5Error("cannot open HDF5 file '" + path + "': no such file");
  }
  if (!is_hdf5(path)) throw Hdf5Error("cannot open '" + path + "': not an HDF5 file");
  const ErrorGuard guard;
  const hid_t f = H5Fopen(path.c_str(), mode == FileMode::kReadOnly ? H5F_ACC_RDONLY : H5F_ACC_RDWR,
                          H5P_DEFAULT);
  if (f < 0) fail_path("cannot open HDF5 file", path);
  return File(f);
}

void File::flush() const {
  const ErrorGuard guard;
  require_writable(id());
  if (H5Fflush(id(), H5F_SCOPE_GLOBAL) < 0) fail("cannot flush HDF5 file", id());
}

bool is_hdf5(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  const ErrorGuard guard;
  const htri_t r = H5Fis_hdf5(path.c_str());
  H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

}  // namespace granular::io::h5
