/// @file test_hdf5.cpp
/// Unit tests of the RAII layer over the HDF5 C API (sim/io/hdf5.hpp). Tier: unit. All
/// comparisons are exact: the layer must round-trip values without conversion.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "sim/io/hdf5.hpp"
#include "tests/io/io_test_util.hpp"

namespace granular::io {
namespace {

using h5::DType;
using test::ScratchDir;

TEST(Hdf5, AttributesRoundTripAllTypes) {
  const ScratchDir dir;
  const std::string path = dir.file("attrs.h5");
  const std::vector<std::int64_t> ints = {1, -2, std::numeric_limits<std::int64_t>::max()};
  const std::vector<double> reals = {0.1, -0.0, std::numeric_limits<double>::denorm_min()};
  const std::vector<std::string> words = {"periodic", "none", ""};
  {
    const auto f = h5::File::create(path);
    const auto g = f.create_group("a/b");  // intermediate group created
    g.set_attr("s", "hello world");
    g.set_attr("empty", "");
    g.set_attr_vlen("vlen", "0.0048 m");
    g.set_attr("d", 1.0 / 3.0);
    g.set_attr("i", std::int64_t{-42});
    g.set_attr("u", std::numeric_limits<std::uint64_t>::max());
    g.set_attr("ints", std::span<const std::int64_t>(ints));
    g.set_attr("reals", std::span<const double>(reals));
    g.set_attr("words", std::span<const std::string>(words));
    g.set_attr("i", std::int64_t{7});  // replaces the earlier value
  }
  const auto f = h5::File::open(path);
  const auto g = f.open_group("a/b");
  EXPECT_EQ(g.path(), "/a/b");
  EXPECT_EQ(g.attr_string("s"), "hello world");
  EXPECT_EQ(g.attr_string("empty"), "");
  EXPECT_EQ(g.attr_string("vlen"), "0.0048 m");
  EXPECT_TRUE(test::same_bits(g.attr_double("d"), 1.0 / 3.0));
  EXPECT_EQ(g.attr_int64("i"), 7);
  EXPECT_EQ(g.attr_uint64("u"), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(g.attr_int64_array("ints"), ints);
  EXPECT_TRUE(test::same_bits(g.attr_double_array("reals"), reals));
  EXPECT_EQ(g.attr_string_array("words"), words);
  EXPECT_EQ(g.attr_shape("words"), (std::vector<std::uint64_t>{3}));
  EXPECT_TRUE(g.attr_shape("d").empty());
  EXPECT_TRUE(g.has_attr("s"));
  EXPECT_FALSE(g.has_attr("nope"));
  EXPECT_THROW(static_cast<void>(g.attr_double("nope")), h5::Hdf5Error);
  EXPECT_THROW(static_cast<void>(g.attr_double("s")), h5::Hdf5Error);  // string, not a number
  EXPECT_THROW(static_cast<void>(g.attr_string("d")), h5::Hdf5Error);
}

TEST(Hdf5, DatasetsRoundTripExactly) {
  const ScratchDir dir;
  const std::string path = dir.file("data.h5");
  const std::vector<double> d = {
      std::nan(""), -0.0,          std::numeric_limits<double>::infinity(),
      1e-308,       6.02214076e23, -1.0 / 7.0};
  const std::vector<std::int64_t> i64 = {std::numeric_limits<std::int64_t>::min(), 0, 5, 9};
  const std::vector<std::int32_t> i32 = {-1, 2, -3, 4, -5, 6};
  const std::vector<std::uint8_t> u8 = {0, 1, 255};
  {
    const auto f = h5::File::create(path);
    f.write_dataset("d", std::span<const double>(d), {2, 3});
    f.write_dataset("i64", std::span<const std::int64_t>(i64));
    f.write_dataset("i32", std::span<const std::int32_t>(i32), {3, 2});
    f.write_dataset("u8", std::span<const std::uint8_t>(u8));
    h5::DatasetOptions zip;
    zip.deflate = 6;
    f.write_dataset("zipped", std::span<const double>(d), {6}, zip);
    f.write_dataset("empty", std::span<const double>(), {0, 3});
    f.write_string_dataset("text", "line 1\nline 2 \xcf\x83\n");
    f.write_scalar("scalar_i", std::int64_t{-3});
    f.write_scalar("scalar_d", 2.5);
    EXPECT_THROW(f.create_dataset("bad", DType::kFloat64, {2}).write(std::span<const double>(d)),
                 h5::Hdf5Error);  // 6 values for 2 slots
  }
  const auto f = h5::File::open(path);
  EXPECT_TRUE(test::same_bits(f.open_dataset("d").read<double>(), d));
  EXPECT_EQ(f.open_dataset("d").shape(), (std::vector<std::uint64_t>{2, 3}));
  EXPECT_EQ(f.open_dataset("d").dtype(), DType::kFloat64);
  EXPECT_EQ(f.open_dataset("i64").read<std::int64_t>(), i64);
  EXPECT_EQ(f.open_dataset("i64").dtype(), DType::kInt64);
  EXPECT_EQ(f.open_dataset("i32").read<std::int32_t>(), i32);
  EXPECT_EQ(f.open_dataset("i32").dtype(), DType::kInt32);
  EXPECT_EQ(f.open_dataset("u8").read<std::uint8_t>(), u8);
  EXPECT_EQ(f.open_dataset("u8").dtype(), DType::kUInt8);
  EXPECT_TRUE(test::same_bits(f.open_dataset("zipped").read<double>(), d));
  EXPECT_TRUE(f.open_dataset("empty").read<double>().empty());
  EXPECT_EQ(f.open_dataset("empty").shape(), (std::vector<std::uint64_t>{0, 3}));
  EXPECT_EQ(f.open_dataset("text").read_string(), "line 1\nline 2 \xcf\x83\n");
  EXPECT_EQ(f.open_dataset("scalar_i").read<std::int64_t>(), std::vector<std::int64_t>{-3});
  EXPECT_TRUE(f.open_dataset("scalar_d").shape().empty());
}

TEST(Hdf5, ExtendibleAppendAndRows) {
  const ScratchDir dir;
  const std::string path = dir.file("append.h5");
  {
    const auto f = h5::File::create(path);
    h5::DatasetOptions opts;
    opts.extendible = true;
    const auto rows = f.create_dataset("rows", DType::kFloat64, {0, 2, 3}, opts);
    std::vector<double> all;
    for (int k = 0; k < 5; ++k) {
      std::vector<double> frame(6);
      for (int j = 0; j < 6; ++j) frame[static_cast<std::size_t>(j)] = 10.0 * k + j;
      rows.append(std::span<const double>(frame));
      all.insert(all.end(), frame.begin(), frame.end());
    }
    // Two rows at once.
    const std::vector<double> two(12, -1.5);
    rows.append(std::span<const double>(two));
    EXPECT_EQ(rows.shape(), (std::vector<std::uint64_t>{7, 2, 3}));
    EXPECT_THROW(rows.append(std::span<const double>(two.data(), 5)), h5::Hdf5Error);
    const auto steps = f.create_dataset("steps", DType::kInt64, {0}, opts);
    for (std::int64_t s = 0; s < 5000; ++s) steps.append(std::span<const std::int64_t>(&s, 1));
  }
  const auto f = h5::File::open(path);
  const auto rows = f.open_dataset("rows");
  EXPECT_EQ(rows.shape(), (std::vector<std::uint64_t>{7, 2, 3}));
  EXPECT_EQ(rows.read_row<double>(3), (std::vector<double>{30, 31, 32, 33, 34, 35}));
  EXPECT_EQ(rows.read_row<double>(6), std::vector<double>(6, -1.5));
  EXPECT_THROW(static_cast<void>(rows.read_row<double>(7)), h5::Hdf5Error);
  const auto steps = f.open_dataset("steps").read<std::int64_t>();
  ASSERT_EQ(steps.size(), 5000U);
  for (std::size_t s = 0; s < steps.size(); ++s) ASSERT_EQ(steps[s], static_cast<std::int64_t>(s));
}

TEST(Hdf5, GroupsLinksAndMembers) {
  const ScratchDir dir;
  const std::string path = dir.file("links.h5");
  const auto f = h5::File::create(path);
  const auto g = f.create_group("p/position");
  const std::vector<double> t = {0.0, 0.5};
  g.write_dataset("time", std::span<const double>(t));
  const auto v = f.create_group("p/velocity");
  v.hard_link("/p/position/time", "time");
  EXPECT_EQ(v.open_dataset("time").read<double>(), t);
  EXPECT_TRUE(f.exists("p/velocity/time"));
  EXPECT_TRUE(f.exists("/p/position"));
  EXPECT_FALSE(f.exists("p/nothing/time"));  // intermediate missing: false, not an error
  EXPECT_FALSE(f.exists("q"));
  EXPECT_TRUE(f.is_group("p"));
  EXPECT_FALSE(f.is_dataset("p"));
  EXPECT_TRUE(f.is_dataset("p/position/time"));
  EXPECT_EQ(f.open_group("p").members(), (std::vector<std::string>{"position", "velocity"}));
  EXPECT_THROW(static_cast<void>(f.open_group("q")), h5::Hdf5Error);
  EXPECT_THROW(static_cast<void>(f.open_dataset("p/x")), h5::Hdf5Error);
  EXPECT_THROW(static_cast<void>(f.create_group("p")), h5::Hdf5Error);  // already exists
  const auto again = f.require_group("p");
  EXPECT_EQ(again.path(), "/p");
}

TEST(Hdf5, OpenErrorsNameThePathAndPrintNothing) {
  const ScratchDir dir;
  const std::string missing = dir.file("missing.h5");
  const std::string text = dir.file("text.h5");
  std::ofstream(text) << "not an HDF5 file\n";
  ::testing::internal::CaptureStderr();
  try {
    static_cast<void>(h5::File::open(missing));
    ADD_FAILURE() << "opening a missing file did not throw";
  } catch (const h5::Hdf5Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  try {
    static_cast<void>(h5::File::open(text));
    ADD_FAILURE() << "opening a text file did not throw";
  } catch (const h5::Hdf5Error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
  {
    const auto f = h5::File::create(dir.file("ok.h5"));
    static_cast<void>(f.create_group("x"));
    EXPECT_THROW(static_cast<void>(f.create_group("x")), h5::Hdf5Error);  // HDF5-level failure
    EXPECT_THROW(static_cast<void>(f.open_dataset("x")), h5::Hdf5Error);  // a group
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "") << "HDF5 printed its error stack";
  EXPECT_FALSE(h5::is_hdf5(missing));
  EXPECT_FALSE(h5::is_hdf5(text));
  EXPECT_TRUE(h5::is_hdf5(dir.file("ok.h5")));
}

// ---- write failures -------------------------------------------------------------------------

/// Writes rows into `path` after making every write to it fail; returns the child's exit code:
/// 0 when the failure was reported naming the file and the errno text, later writes were
/// refused, and every HDF5 identifier was released.
int write_after_failure(const std::string& path, bool already_full) {
  std::string message;
  {
    const auto f = h5::File::create(path);
    h5::DatasetOptions series;
    series.extendible = true;
    const auto d = f.create_dataset("x", DType::kFloat64, {0, 3}, series);
    const auto g = f.create_group("g");
    if (!already_full && !test::make_writes_fail(test::descriptor_of(path))) return 2;
    const std::vector<double> rows(3 * 4000, 0.5);
    try {
      for (int k = 0; k < 100; ++k) {
        d.append(std::span<const double>(rows));
        f.flush();
      }
      return 3;  // a full disk went unnoticed
    } catch (const h5::Hdf5Error& e) {
      message = e.what();
    }
    if (message.find(path) == std::string::npos) return 4;
    if (message.find("No space left on device") == std::string::npos) return 5;
    for (int k = 0; k < 4; ++k) {  // every later write is refused
      try {
        if (k == 0) d.append(std::span<const double>(rows));
        if (k == 1) g.set_attr("a", 1.0);
        if (k == 2) static_cast<void>(f.create_group("h"));
        if (k == 3) f.flush();
        return 6 + k;
      } catch (const h5::Hdf5Error&) {  // NOLINT(bugprone-empty-catch): expected
      }
    }
  }  // every handle is closed here, without an exception escaping a destructor
  if (H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) != 0) return 10;
  std::fprintf(stderr, "%s\n", message.c_str());
  return 0;
}

TEST(Hdf5, InjectedWriteFailureIsReportedAndShutdownIsClean) {
  const ScratchDir dir;
  const std::string path = dir.file("full.h5");
  test::expect_clean_failure(
      test::run_in_child(dir.path(), [&] { return write_after_failure(path, false); }), path);
}

TEST(Hdf5, FullTmpfsIsReportedAndShutdownIsClean) {
  const test::SmallTmpfs fs("400k");
  if (!fs.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const ScratchDir dir;  // the child's stderr log lives outside the full file system
  const std::string path = fs.file("full.h5");
  test::expect_clean_failure(
      test::run_in_child(dir.path(), [&] { return write_after_failure(path, true); }), path);
}

TEST(Hdf5, CreateOnFullFileSystemIsReported) {
  const test::SmallTmpfs fs("64k");
  if (!fs.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const ScratchDir dir;
  const std::string path = fs.file("new.h5");
  test::fill_file_system(fs.path());
  const auto r = test::run_in_child(dir.path(), [&] {
    try {
      const auto f = h5::File::create(path);
      static_cast<void>(f.create_group("a"));
      f.flush();
      return 3;
    } catch (const h5::Hdf5Error& e) {
      std::fprintf(stderr, "%s\n", e.what());
    }
    return H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) == 0 ? 0 : 10;
  });
  test::expect_clean_failure(r, path);
}

}  // namespace
}  // namespace granular::io
