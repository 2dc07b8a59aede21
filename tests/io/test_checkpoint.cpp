/// @file test_checkpoint.cpp
/// Checkpoint round trips and error reporting (sim/io/checkpoint.hpp). Tier: unit. Every
/// comparison is bitwise: a restart must continue the run exactly. Seeds are fixed.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <spawn.h>
#include <sys/wait.h>
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <system_error>

#include "sim/io/atomic_file.hpp"
#include "sim/io/checkpoint.hpp"
#include "sim/io/hdf5.hpp"
#include "tests/io/io_test_util.hpp"

namespace granular::io {
namespace {

using test::same_bits;
using test::ScratchDir;

CheckpointData make_data(std::size_t n, bool with_omega, bool with_le_shift) {
  CheckpointData d;
  d.state = test::make_state(n, 20020817, with_omega, with_le_shift);
  d.engine = "dem";
  d.scene_toml = "version = 1\n[particles]\ndiameter = \"4.8 mm\" # sigma \xcf\x83\n";
  d.code_version = "v0.1.0-3-gabcdef-dirty";
  d.rng_state = "1234567890 987654321 42";
  d.counters = {.events = 123456789012LL,
                .collisions = 98765,
                .cell_crossings = 5,
                .invalid_events = 6,
                .regularised = 7,
                .steps = 8,
                .force_evaluations = 9};
  d.extra.real["contact_history"] = {0.25, -1e-300, 3.0};
  d.extra.real["empty"] = {};
  d.extra.integer["contact_pairs"] = {0, 1, 2, 5, std::numeric_limits<std::int64_t>::min()};
  d.accumulators["stress_sum"] = {1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0};
  d.accumulators["count"] = {17.0};
  return d;
}

void expect_equal(const CheckpointData& a, const CheckpointData& b) {
  const auto& s = a.state;
  const auto& t = b.state;
  EXPECT_TRUE(same_bits(s.time, t.time));
  EXPECT_TRUE(same_bits(s.box.length, t.box.length));
  EXPECT_TRUE(same_bits(s.box.shear_rate, t.box.shear_rate));
  EXPECT_TRUE(same_bits(s.box.le_offset, t.box.le_offset));
  EXPECT_TRUE(same_bits(s.x, t.x));
  EXPECT_TRUE(same_bits(s.v, t.v));
  EXPECT_TRUE(same_bits(s.omega, t.omega));
  EXPECT_EQ(s.image, t.image);
  EXPECT_TRUE(same_bits(s.le_shift_x, t.le_shift_x));
  EXPECT_EQ(s.species, t.species);
  EXPECT_EQ(a.engine, b.engine);
  EXPECT_EQ(a.scene_toml, b.scene_toml);
  EXPECT_EQ(a.code_version, b.code_version);
  EXPECT_EQ(a.rng_state, b.rng_state);
  EXPECT_EQ(a.counters.events, b.counters.events);
  EXPECT_EQ(a.counters.collisions, b.counters.collisions);
  EXPECT_EQ(a.counters.cell_crossings, b.counters.cell_crossings);
  EXPECT_EQ(a.counters.invalid_events, b.counters.invalid_events);
  EXPECT_EQ(a.counters.regularised, b.counters.regularised);
  EXPECT_EQ(a.counters.steps, b.counters.steps);
  EXPECT_EQ(a.counters.force_evaluations, b.counters.force_evaluations);
  ASSERT_EQ(a.extra.real.size(), b.extra.real.size());
  for (const auto& [name, v] : a.extra.real) {
    ASSERT_TRUE(b.extra.real.contains(name)) << name;
    EXPECT_TRUE(same_bits(v, b.extra.real.at(name))) << name;
  }
  EXPECT_EQ(a.extra.integer, b.extra.integer);
  ASSERT_EQ(a.accumulators.size(), b.accumulators.size());
  for (const auto& [name, v] : a.accumulators) {
    ASSERT_TRUE(b.accumulators.contains(name)) << name;
    EXPECT_TRUE(same_bits(v, b.accumulators.at(name))) << name;
  }
}

TEST(Checkpoint, RoundTripAllFieldsExactly) {
  const ScratchDir dir;
  const std::string path = dir.file("run.ckpt.h5");
  const CheckpointData d = make_data(257, true, true);
  write_checkpoint(path, d);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  expect_equal(d, read_checkpoint(path));
}

TEST(Checkpoint, RoundTripEmptyOptionalArrays) {
  const ScratchDir dir;
  const std::string path = dir.file("smooth.h5");
  CheckpointData d = make_data(10, false, false);
  d.extra = {};
  d.accumulators = {};
  d.rng_state = "";
  const CheckpointData r = (write_checkpoint(path, d), read_checkpoint(path));
  EXPECT_TRUE(r.state.omega.empty());
  EXPECT_TRUE(r.state.le_shift_x.empty());
  EXPECT_TRUE(r.extra.real.empty());
  EXPECT_TRUE(r.accumulators.empty());
  expect_equal(d, r);
}

TEST(Checkpoint, RoundTripZeroParticles) {
  const ScratchDir dir;
  const std::string path = dir.file("zero.h5");
  const CheckpointData d = make_data(0, false, false);
  write_checkpoint(path, d);
  expect_equal(d, read_checkpoint(path));
}

TEST(Checkpoint, SpecialDoublesKeepTheirBits) {
  const ScratchDir dir;
  const std::string path = dir.file("special.h5");
  CheckpointData d = make_data(3, true, true);
  const double quiet_nan = std::numeric_limits<double>::quiet_NaN();
  const double neg_nan = -std::nan("0x5");  // sign bit and payload must survive
  d.state.x[0] = core::Vec3(-0.0, std::numeric_limits<double>::denorm_min(),
                            std::numeric_limits<double>::max());
  d.state.v[1] = core::Vec3(std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(), quiet_nan);
  d.accumulators["nan"] = {neg_nan, quiet_nan};
  write_checkpoint(path, d);
  const CheckpointData r = read_checkpoint(path);
  EXPECT_TRUE(std::signbit(r.state.x[0][0]));
  EXPECT_TRUE(std::isnan(r.state.v[1][2]));
  expect_equal(d, r);
}

TEST(Checkpoint, LargeStateIsFastAndExact) {
  const ScratchDir dir;
  const std::string path = dir.file("large.h5");
  const CheckpointData d = make_data(100000, true, true);
  const auto t0 = std::chrono::steady_clock::now();
  write_checkpoint(path, d);
  const auto t1 = std::chrono::steady_clock::now();
  const CheckpointData r = read_checkpoint(path);
  const auto t2 = std::chrono::steady_clock::now();
  expect_equal(d, r);
  const double write_s = std::chrono::duration<double>(t1 - t0).count();
  const double read_s = std::chrono::duration<double>(t2 - t1).count();
  RecordProperty("write_seconds", std::to_string(write_s));
  RecordProperty("read_seconds", std::to_string(read_s));
  std::printf("N=1e5 checkpoint: write %.3f s, read %.3f s, %.1f MB\n", write_s, read_s,
              static_cast<double>(std::filesystem::file_size(path)) / 1e6);
  // Generous bound (the measured time is ~0.1 s; a shared CI core may be 10x slower): a
  // checkpoint must never dominate a run that writes one every few minutes.
  EXPECT_LT(write_s + read_s, 10.0);
}

TEST(Checkpoint, OverwriteReplacesAndFailedWriteKeepsPrevious) {
  const ScratchDir dir;
  const std::string path = dir.file("ckpt.h5");
  const CheckpointData a = make_data(20, true, false);
  CheckpointData b = make_data(30, false, true);
  b.rng_state = "second";
  write_checkpoint(path, a);
  write_checkpoint(path, b);
  expect_equal(b, read_checkpoint(path));

  // Inconsistent state: rejected before anything is written.
  CheckpointData bad = a;
  bad.state.v.pop_back();
  EXPECT_THROW(write_checkpoint(path, bad), std::invalid_argument);
  bad = a;
  bad.accumulators["a/b"] = {1.0};
  EXPECT_THROW(write_checkpoint(path, bad), std::invalid_argument);
  expect_equal(b, read_checkpoint(path));

  // An I/O failure while writing the temporary file (here: a directory blocks its path) must
  // leave the previous checkpoint readable and unchanged.
  std::filesystem::create_directory(path + ".tmp");
  std::filesystem::create_directory(path + ".tmp/blocker");  // non-empty: cleanup cannot remove
  EXPECT_ANY_THROW(write_checkpoint(path, a));
  expect_equal(b, read_checkpoint(path));
}

TEST(Checkpoint, ArraysStreamedFromASinkRoundTripAndDuplicatesAreRefused) {
  const ScratchDir dir;
  const std::string path = dir.file("ckpt.h5");
  const CheckpointData d = make_data(300, true, true);
  // The engine's arrays come one by one from the callback, not from a RestartExtra copy.
  const CheckpointSource src{d.state,
                             [&d](core::RestartSink& sink) {
                               for (const auto& [name, v] : d.extra.real) sink.real(name, v);
                               for (const auto& [name, v] : d.extra.integer) sink.integer(name, v);
                             },
                             d.counters, d.engine, d.scene_toml, d.code_version, d.rng_state,
                             d.accumulators};
  write_checkpoint(path, src);
  ASSERT_FALSE(d.extra.real.empty());
  ASSERT_FALSE(d.extra.integer.empty());
  expect_equal(d, read_checkpoint(path));

  // A sink that puts one name twice (or a bad name) fails; the previous file stays.
  const std::vector<double> one = {1.0};
  for (const std::string name : {"twice", "a/b"}) {
    CheckpointSource bad = src;
    bad.extra = [&](core::RestartSink& sink) {
      sink.real("twice", one);
      sink.real(name, one);
    };
    EXPECT_THROW(write_checkpoint(path, bad), std::invalid_argument) << name;
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    expect_equal(d, read_checkpoint(path));
  }
}

// Arrays given row by row (RestartSink::real_rows / integer_rows, which a checkpoint file takes
// in blocks of 16384 rows) read back as the same flat arrays; more rows than one block, and an
// empty one. A row of the wrong length is an error, and the previous file stays.
TEST(Checkpoint, ArraysGivenRowByRowRoundTripInBlocks) {
  const ScratchDir dir;
  const std::string path = dir.file("ckpt.h5");
  CheckpointData d = make_data(50, false, false);
  d.extra = {};  // only the arrays below
  const std::size_t rows = 40000;  // 2 full blocks and a partial one
  std::vector<double> xs(3 * rows);
  std::vector<std::int64_t> ks(2 * rows);
  for (std::size_t k = 0; k < rows; ++k) {
    for (std::size_t c = 0; c < 3; ++c) xs[3 * k + c] = 0.25 * static_cast<double>(k) + c;
    for (std::size_t c = 0; c < 2; ++c) ks[2 * k + c] = 7 * static_cast<std::int64_t>(k) - c;
  }
  d.extra.real["rows_x"] = xs;
  d.extra.real["rows_empty"] = {};
  d.extra.integer["rows_k"] = ks;
  const CheckpointSource src{
      d.state,
      [&](core::RestartSink& sink) {
        sink.real_rows("rows_x", rows, 3, [&](std::size_t k, std::vector<double>& out) {
          for (std::size_t c = 0; c < 3; ++c) out.push_back(xs[3 * k + c]);
        });
        sink.real_rows("rows_empty", 0, 3, [](std::size_t, std::vector<double>&) {});
        sink.integer_rows("rows_k", rows, 2, [&](std::size_t k, std::vector<std::int64_t>& out) {
          for (std::size_t c = 0; c < 2; ++c) out.push_back(ks[2 * k + c]);
        });
      },
      d.counters, d.engine, d.scene_toml, d.code_version, d.rng_state, d.accumulators};
  write_checkpoint(path, src);
  expect_equal(d, read_checkpoint(path));

  CheckpointSource bad = src;
  bad.extra = [](core::RestartSink& sink) {
    sink.real_rows("short", 10, 3, [](std::size_t k, std::vector<double>& out) {
      out.push_back(1.0);
      if (k != 4) out.push_back(2.0), out.push_back(3.0);
    });
  };
  EXPECT_THROW(write_checkpoint(path, bad), std::logic_error);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  expect_equal(d, read_checkpoint(path));
}

/// Reads `path` expecting a CheckpointError that names the file and `field`.
void expect_error(const std::string& path, const std::string& field) {
  try {
    static_cast<void>(read_checkpoint(path));
    ADD_FAILURE() << "reading " << path << " did not throw";
  } catch (const CheckpointError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, MissingOrForeignFile) {
  const ScratchDir dir;
  expect_error(dir.file("nope.h5"), "/");
  const std::string text = dir.file("text.h5");
  std::ofstream(text) << "[particles]\n";
  expect_error(text, "/");
  const std::string other = dir.file("other.h5");
  static_cast<void>(h5::File::create(other).create_group("h5md"));
  expect_error(other, "/@format");
}

TEST(Checkpoint, WrongVersionIsRejected) {
  const ScratchDir dir;
  const std::string path = dir.file("v2.h5");
  write_checkpoint(path, make_data(4, true, true));
  h5::File::open(path, h5::FileMode::kReadWrite)
      .set_attr("format_version", kCheckpointFormatVersion + 1);
  expect_error(path, "/@format_version");
}

/// Copies `src` to `dst`, applies `edit` to the copy through the HDF5 C API, and expects
/// read_checkpoint(dst) to fail naming `field`.
template <typename Edit>
void expect_error_after(const std::string& src, const std::string& dst, const std::string& field,
                        Edit edit) {
  std::filesystem::copy_file(src, dst);
  const hid_t f = H5Fopen(dst.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  edit(f);
  ASSERT_GE(H5Fclose(f), 0);
  expect_error(dst, field);
}

void replace_with_doubles(hid_t f, const char* name, std::vector<hsize_t> dims) {
  ASSERT_GE(H5Ldelete(f, name, H5P_DEFAULT), 0);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t d = H5Dcreate2(f, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  H5Dclose(d);
  H5Sclose(space);
}

TEST(Checkpoint, MissingOrMalformedFieldsAreNamed) {
  const ScratchDir dir;
  const std::string base = dir.file("base.h5");
  const std::size_t n = 4;
  write_checkpoint(base, make_data(n, true, true));
  expect_error_after(base, dir.file("no_v.h5"), "/state/v",
                     [](hid_t f) { ASSERT_GE(H5Ldelete(f, "/state/v", H5P_DEFAULT), 0); });
  expect_error_after(base, dir.file("no_rng.h5"), "/meta/rng_state",
                     [](hid_t f) { ASSERT_GE(H5Ldelete(f, "/meta/rng_state", H5P_DEFAULT), 0); });
  expect_error_after(base, dir.file("no_steps.h5"), "/counters@steps", [](hid_t f) {
    ASSERT_GE(H5Adelete_by_name(f, "/counters", "steps", H5P_DEFAULT), 0);
  });
  expect_error_after(base, dir.file("no_time.h5"), "/state@time", [](hid_t f) {
    ASSERT_GE(H5Adelete_by_name(f, "/state", "time", H5P_DEFAULT), 0);
  });
  expect_error_after(base, dir.file("no_acc.h5"), "/accumulators",
                     [](hid_t f) { ASSERT_GE(H5Ldelete(f, "/accumulators", H5P_DEFAULT), 0); });
  expect_error_after(base, dir.file("species_type.h5"), "/state/species",
                     [&](hid_t f) { replace_with_doubles(f, "/state/species", {n}); });
  expect_error_after(base, dir.file("x_shape.h5"), "/state/x", [&](hid_t f) {
    replace_with_doubles(f, "/state/x", {n, 2});
  });
  expect_error_after(base, dir.file("v_length.h5"), "/state/v", [&](hid_t f) {
    replace_with_doubles(f, "/state/v", {n - 1, 3});
  });
  expect_error_after(base, dir.file("extra_shape.h5"), "/restart_extra/real/contact_history",
                     [&](hid_t f) {
                       replace_with_doubles(f, "/restart_extra/real/contact_history", {3, 1});
                     });
}

// ---- integrity: checksums, manifests, particle count ----------------------------------------

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Flips one byte in the middle of the first occurrence of `pattern` in the file.
void flip_byte_inside(const std::string& path, const std::string& pattern) {
  std::string bytes = read_bytes(path);
  const auto at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos) << "pattern not found in " << path;
  ASSERT_EQ(bytes.find(pattern, at + 1), std::string::npos) << "pattern not unique";
  bytes[at + pattern.size() / 2] = static_cast<char>(bytes[at + pattern.size() / 2] ^ 0x10);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

template <typename T>
std::string bytes_of(const std::vector<T>& v) {
  return {reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)};
}

/// Reads `path` expecting a CheckpointError for `field` that reports corruption.
void expect_corruption(const std::string& path, const std::string& field) {
  expect_error(path, field);
  try {
    static_cast<void>(read_checkpoint(path));
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("corrupted"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, FlippedDataBytesAreReportedAsCorruption) {
  const ScratchDir dir;
  const CheckpointData d = make_data(64, true, true);
  const std::string base = dir.file("base.h5");
  write_checkpoint(base, d);
  struct Case {
    const char* name;
    std::string field;
    std::string pattern;
  };
  std::vector<double> x;
  for (const auto& p : d.state.x) x.insert(x.end(), p.data(), p.data() + 3);
  std::vector<double> v;
  for (const auto& p : d.state.v) v.insert(v.end(), p.data(), p.data() + 3);
  const std::vector<Case> cases = {
      {"x.h5", "/state/x", bytes_of(x)},
      {"v.h5", "/state/v", bytes_of(v)},
      {"extra.h5", "/restart_extra/integer/contact_pairs",
       bytes_of(d.extra.integer.at("contact_pairs"))},
      {"acc.h5", "/accumulators/stress_sum", bytes_of(d.accumulators.at("stress_sum"))},
      {"rng.h5", "/meta/rng_state", d.rng_state},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.field);
    const std::string path = dir.file(c.name);
    std::filesystem::copy_file(base, path);
    flip_byte_inside(path, c.pattern);
    expect_corruption(path, c.field);
  }
}

/// Child role of CorruptedMetadataIsReportedAndShutdownIsQuiet: reads the corrupted file named
/// by the environment and exits (HDF5's shutdown runs at that exit). Returns only when the
/// process is not that child.
void corrupted_metadata_child() {
  const char* file = std::getenv("GRANULAR_TEST_CORRUPT_FILE");
  const char* log = std::getenv("GRANULAR_TEST_CORRUPT_LOG");
  if (file == nullptr || log == nullptr) return;
  if (std::freopen(log, "w", stderr) == nullptr) std::_Exit(98);
#if defined(__SANITIZE_ADDRESS__)
  // HDF5 1.10 itself leaks blocks when it fails to load a corrupted object header; that library
  // defect is not what the test is about, so LeakSanitizer ignores what the read allocates.
  __lsan_disable();
#endif
  int code = 0;
  try {
    static_cast<void>(read_checkpoint(file));
    code = 3;
  } catch (const CheckpointError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    if (e.field() != "/meta") code = 4;
    if (std::string(e.what()).find("corrupted") == std::string::npos) code = 5;
  }
  std::exit(code);
}

TEST(Checkpoint, CorruptedMetadataIsReportedAndShutdownIsQuiet) {
  corrupted_metadata_child();
  // The attribute name "code_version" lives in the object header of /meta, which carries a
  // checksum; HDF5 1.10 leaks internal blocks when such a header fails to load, and its library
  // shutdown then printed "infinite loop closing library". The read runs in a fresh process of
  // this test binary, so that its exit (and HDF5's shutdown) can be watched.
  const ScratchDir dir;
  const std::string path = dir.file("meta.h5");
  const std::string log = dir.file("child_stderr.txt");
  write_checkpoint(path, make_data(8, true, true));
  flip_byte_inside(path, "code_version");
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  std::string filter = "--gtest_filter=Checkpoint.CorruptedMetadataIsReportedAndShutdownIsQuiet";
  std::vector<char*> argv = {const_cast<char*>(self.c_str()), filter.data(), nullptr};
  ::setenv("GRANULAR_TEST_CORRUPT_FILE", path.c_str(), 1);
  ::setenv("GRANULAR_TEST_CORRUPT_LOG", log.c_str(), 1);
  pid_t pid = -1;
  const int spawned = ::posix_spawn(&pid, self.c_str(), nullptr, nullptr, argv.data(), environ);
  ::unsetenv("GRANULAR_TEST_CORRUPT_FILE");
  ::unsetenv("GRANULAR_TEST_CORRUPT_LOG");
  ASSERT_EQ(spawned, 0);
  test::expect_clean_failure(test::wait_for_child(pid, log), path);
}

TEST(Checkpoint, ArraysDifferingFromTheManifestAreRejected) {
  const ScratchDir dir;
  const std::string base = dir.file("base.h5");
  write_checkpoint(base, make_data(4, true, true));
  const auto shorten = [](const char* name, hsize_t n) {
    return [=](hid_t f) { replace_with_doubles(f, name, {n}); };
  };
  // stress_sum holds 9 values, contact_history 3.
  expect_error_after(base, dir.file("short_acc.h5"), "/accumulators/stress_sum",
                     shorten("/accumulators/stress_sum", 8));
  expect_error_after(base, dir.file("long_extra.h5"), "/restart_extra/real/contact_history",
                     shorten("/restart_extra/real/contact_history", 4));
  expect_error_after(base, dir.file("no_count.h5"), "/accumulators/count", [](hid_t f) {
    ASSERT_GE(H5Ldelete(f, "/accumulators/count", H5P_DEFAULT), 0);
  });
  expect_error_after(base, dir.file("added.h5"), "/accumulators/added", [](hid_t f) {
    const hsize_t one = 1;
    const hid_t space = H5Screate_simple(1, &one, nullptr);
    const hid_t d = H5Dcreate2(f, "/accumulators/added", H5T_IEEE_F64LE, space, H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(d, 0);
    H5Dclose(d);
    H5Sclose(space);
  });
  expect_error_after(base, dir.file("no_manifest.h5"), "/accumulators@lengths", [](hid_t f) {
    ASSERT_GE(H5Adelete_by_name(f, "/accumulators", "lengths", H5P_DEFAULT), 0);
  });
}

TEST(Checkpoint, ParticleCountMustMatchEveryArray) {
  const ScratchDir dir;
  const std::string base = dir.file("base.h5");
  const std::size_t n = 5;
  write_checkpoint(base, make_data(n, true, true));
  expect_error_after(base, dir.file("count.h5"), "/state/x", [](hid_t f) {
    const hid_t g = H5Gopen2(f, "/state", H5P_DEFAULT);
    const hid_t a = H5Aopen(g, "particle_count", H5P_DEFAULT);
    const std::int64_t wrong = 6;
    ASSERT_GE(H5Awrite(a, H5T_NATIVE_INT64, &wrong), 0);
    H5Aclose(a);
    H5Gclose(g);
  });
  expect_error_after(base, dir.file("omega.h5"), "/state/omega", [&](hid_t f) {
    replace_with_doubles(f, "/state/omega", {n - 1, 3});
  });
  expect_error_after(base, dir.file("shift.h5"), "/state/le_shift_x",
                     [&](hid_t f) { replace_with_doubles(f, "/state/le_shift_x", {n + 1}); });
}

TEST(Checkpoint, VersionOneFilesAreStillRead) {
  // A version 1 file is a version 2 file without checksums, manifests and particle count.
  const ScratchDir dir;
  const std::string path = dir.file("v1.h5");
  const CheckpointData d = make_data(7, true, true);
  write_checkpoint(path, d);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const char* g : {"/restart_extra/real", "/restart_extra/integer", "/accumulators"}) {
    ASSERT_GE(H5Adelete_by_name(f, g, "names", H5P_DEFAULT), 0);
    ASSERT_GE(H5Adelete_by_name(f, g, "lengths", H5P_DEFAULT), 0);
  }
  ASSERT_GE(H5Adelete_by_name(f, "/state", "particle_count", H5P_DEFAULT), 0);
  const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
  const std::int64_t one = 1;
  ASSERT_GE(H5Awrite(a, H5T_NATIVE_INT64, &one), 0);
  H5Aclose(a);
  ASSERT_GE(H5Fclose(f), 0);
  expect_equal(d, read_checkpoint(path));
}

TEST(Checkpoint, ReadOnlyCloseDoesNotThrow) {
  const ScratchDir dir;
  const std::string path = dir.file("ro.h5");
  write_checkpoint(path, make_data(3, false, false));
  h5::File f = h5::File::open(path);
  EXPECT_NO_THROW(f.close());
}

// ---- write failures -------------------------------------------------------------------------

/// Disarms the write-failure hook when a test ends.
struct HookReset {
  HookReset() = default;
  HookReset(const HookReset&) = delete;
  HookReset& operator=(const HookReset&) = delete;
  ~HookReset() {
    detail::fail_nth_write_for_testing(0, 0);
    detail::fail_next_sync_for_testing(0);
  }
};

void expect_write_failure(const std::string& path, const CheckpointData& d) {
  try {
    write_checkpoint(path, d);
    ADD_FAILURE() << "write_checkpoint did not throw";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ".tmp"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(Checkpoint, InjectedSyncFailureKeepsPreviousCheckpoint) {
  // The file is written in place by HDF5 (a failed write there: FullTmpfs below); a full disk
  // that shows only when the data are synced must fail the same way.
  const HookReset reset;
  const ScratchDir dir;
  const std::string path = dir.file("checkpoint.h5");
  const CheckpointData a = make_data(20, true, false);
  write_checkpoint(path, a);
  detail::fail_next_sync_for_testing(ENOSPC);
  expect_write_failure(path, make_data(100000, true, true));
  expect_equal(a, read_checkpoint(path));
  write_checkpoint(path, a);  // the hook fires once
  expect_equal(a, read_checkpoint(path));
}

TEST(Checkpoint, FullTmpfsKeepsPreviousCheckpoint) {
  const test::SmallTmpfs fs("400k");
  if (!fs.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const std::string path = fs.file("checkpoint.h5");
  const CheckpointData a = make_data(200, true, true);
  write_checkpoint(path, a);
  expect_write_failure(path, make_data(20000, true, true));  // ~2 MB
  expect_equal(a, read_checkpoint(path));
  // Fill the rest: even a small checkpoint fails cleanly, the previous one stays.
  test::fill_file_system(fs.path());
  expect_write_failure(path, make_data(100, true, true));
  expect_equal(a, read_checkpoint(path));
}

}  // namespace
}  // namespace granular::io
