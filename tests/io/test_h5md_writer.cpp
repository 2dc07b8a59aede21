/// @file test_h5md_writer.cpp
/// H5MD writer structure checks (sim/io/h5md_writer.hpp), read back with the plain HDF5 C API
/// so that the test does not trust the wrapper it exercises, plus one h5py check. Tier: unit.
/// Values are compared exactly (the writer stores doubles unconverted). Seeds are fixed.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "sim/io/h5md_writer.hpp"
#include "tests/io/io_test_util.hpp"

namespace granular::io {
namespace {

using test::ScratchDir;

H5mdHeader make_header() {
  H5mdHeader h;
  h.scene_toml = "version = 1\nseed = 7\n";
  h.code_version = "v0.1.0-test";
  h.engine = "edmd";
  h.units = {.length = 0.0048, .mass = 1.2e-4, .time = 0.5};
  h.seed = 18446744073709551557ULL;  // largest 64-bit prime: needs the uint64 attribute
  h.author = "io test";
  return h;
}

// ---- minimal C-API readers (independent of sim/io/hdf5.cpp) ------------------------------

std::vector<hsize_t> shape_of(hid_t file, const std::string& path) {
  const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  const hid_t s = H5Dget_space(d);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)));
  H5Sget_simple_extent_dims(s, dims.data(), nullptr);
  H5Sclose(s);
  H5Dclose(d);
  return dims;
}

template <typename T>
std::vector<T> read_all(hid_t file, const std::string& path, hid_t memtype) {
  const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  const hid_t s = H5Dget_space(d);
  std::vector<T> out(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
  if (!out.empty()) {
    EXPECT_GE(H5Dread(d, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), 0);
  }
  H5Sclose(s);
  H5Dclose(d);
  return out;
}

std::vector<std::int64_t> int_attr(hid_t file, const std::string& obj, const std::string& name) {
  const hid_t a = H5Aopen_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << obj << "@" << name;
  const hid_t s = H5Aget_space(a);
  std::vector<std::int64_t> out(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
  H5Aread(a, H5T_NATIVE_INT64, out.data());
  H5Sclose(s);
  H5Aclose(a);
  return out;
}

double double_attr(hid_t file, const std::string& obj, const std::string& name) {
  const hid_t a = H5Aopen_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << obj << "@" << name;
  double v = 0.0;
  H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  return v;
}

/// Strings of a scalar or 1-D string attribute; records whether the type is fixed-length.
std::vector<std::string> string_attr(hid_t file, const std::string& obj, const std::string& name,
                                     bool* fixed_length = nullptr) {
  const hid_t a = H5Aopen_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << obj << "@" << name;
  const hid_t t = H5Aget_type(a);
  const hid_t s = H5Aget_space(a);
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(s));
  std::vector<std::string> out;
  EXPECT_EQ(H5Tget_class(t), H5T_STRING);
  if (H5Tis_variable_str(t) > 0) {
    std::vector<char*> buf(n);
    H5Aread(a, t, buf.data());
    for (char* p : buf) out.emplace_back(p);
    H5Dvlen_reclaim(t, s, H5P_DEFAULT, buf.data());
    if (fixed_length != nullptr) *fixed_length = false;
  } else {
    const std::size_t size = H5Tget_size(t);
    std::vector<char> buf(n * size);
    H5Aread(a, t, buf.data());
    for (std::size_t i = 0; i < n; ++i) {
      std::string v(buf.data() + i * size, size);
      out.push_back(v.substr(0, v.find('\0')));
    }
    if (fixed_length != nullptr) *fixed_length = true;
  }
  H5Sclose(s);
  H5Tclose(t);
  H5Aclose(a);
  return out;
}

unsigned link_count(hid_t file, const std::string& path) {
  H5O_info_t info;
  EXPECT_GE(H5Oget_info_by_name(file, path.c_str(), &info, H5P_DEFAULT), 0) << path;
  return info.rc;
}

haddr_t address(hid_t file, const std::string& path) {
  H5O_info_t info;
  EXPECT_GE(H5Oget_info_by_name(file, path.c_str(), &info, H5P_DEFAULT), 0) << path;
  return info.addr;
}

bool exists(hid_t file, const std::string& path) {
  return H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0;
}

struct FileCloser {
  void operator()(const hid_t* f) const {
    H5Fclose(*f);
    delete f;
  }
};
using FileId = std::unique_ptr<hid_t, FileCloser>;
FileId open_ro(const std::string& path) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << path;
  return FileId(new hid_t(f));
}

// ---- the scenario used by several tests ------------------------------------------------------

constexpr std::size_t kN = 17;

std::vector<core::ParticleState> frames_with_le() {
  std::vector<core::ParticleState> out;
  for (int k = 0; k < 3; ++k) {
    core::ParticleState s = test::make_state(kN, 100 + static_cast<std::uint64_t>(k), true, true);
    s.time = 0.25 * k;
    s.box.length = core::Vec3(8.0, 9.0, 10.0);
    s.box.le_offset = 0.5 * k;
    out.push_back(std::move(s));
  }
  return out;
}

void write_scenario(const std::string& path, const std::vector<core::ParticleState>& frames,
                    const core::Mat3& stress) {
  H5mdWriter w(path, make_header());
  for (const auto& s : frames) {
    w.write_frame(core::Sample{s, 10, 5, true});
    w.write_observable("temperature", static_cast<std::int64_t>(s.time * 100), s.time,
                       1.0 + s.time);
    w.write_observable("stress", static_cast<std::int64_t>(s.time * 100), s.time, stress);
    w.write_observable("mean_velocity", static_cast<std::int64_t>(s.time * 100), s.time,
                       core::Vec3(1.0, 2.0, s.time));
  }
  w.set_observable_unit("stress", unit_string(2.5, "Pa"));
  // on_finish at the time of the last frame must not add a frame.
  w.on_finish(core::Sample{frames.back(), 10, 5, true});
  EXPECT_EQ(w.frames_written(), static_cast<std::int64_t>(frames.size()));
}

core::Mat3 asymmetric_matrix() {
  core::Mat3 m;
  m << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  return m;
}

TEST(H5mdWriter, MetadataGroups) {
  const ScratchDir dir;
  const std::string path = dir.file("meta.h5");
  write_scenario(path, frames_with_le(), asymmetric_matrix());
  const FileId f = open_ro(path);
  const hid_t id = *f;
  EXPECT_EQ(int_attr(id, "/h5md", "version"), (std::vector<std::int64_t>{1, 1}));
  bool fixed = false;
  EXPECT_EQ(string_attr(id, "/h5md/author", "name", &fixed), std::vector<std::string>{"io test"});
  EXPECT_TRUE(fixed) << "H5MD asks for fixed-length strings in /h5md";
  EXPECT_EQ(string_attr(id, "/h5md/creator", "name"), std::vector<std::string>{"granular"});
  EXPECT_EQ(string_attr(id, "/h5md/creator", "version"), std::vector<std::string>{"v0.1.0-test"});
  EXPECT_EQ(int_attr(id, "/h5md/modules/units", "version"), (std::vector<std::int64_t>{1, 0}));
  EXPECT_EQ(string_attr(id, "/h5md/modules/units", "system", &fixed),
            std::vector<std::string>{"SI"});
  EXPECT_FALSE(fixed) << "the units module asks for variable-length strings";

  EXPECT_EQ(string_attr(id, "/parameters", "engine"), std::vector<std::string>{"edmd"});
  EXPECT_EQ(string_attr(id, "/parameters", "particle_group"), std::vector<std::string>{"all"});
  EXPECT_EQ(int_attr(id, "/parameters", "schema_version"),
            std::vector<std::int64_t>{kH5mdSchemaVersion});
  std::uint64_t seed = 0;
  const hid_t a = H5Aopen_by_name(id, "/parameters", "seed", H5P_DEFAULT, H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_UINT64, &seed);
  H5Aclose(a);
  EXPECT_EQ(seed, make_header().seed);
  EXPECT_EQ(double_attr(id, "/parameters/units", "length_m"), 0.0048);
  EXPECT_EQ(double_attr(id, "/parameters/units", "mass_kg"), 1.2e-4);
  EXPECT_EQ(double_attr(id, "/parameters/units", "time_s"), 0.5);
  // scene text: a scalar fixed-length string dataset
  const hid_t d = H5Dopen2(id, "/parameters/scene_toml", H5P_DEFAULT);
  const hid_t t = H5Dget_type(d);
  std::string text(H5Tget_size(t), '\0');
  H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data());
  H5Tclose(t);
  H5Dclose(d);
  EXPECT_EQ(text.substr(0, text.find('\0')), make_header().scene_toml);
}

TEST(H5mdWriter, TrajectoryElements) {
  const ScratchDir dir;
  const std::string path = dir.file("traj.h5");
  const auto frames = frames_with_le();
  write_scenario(path, frames, asymmetric_matrix());
  const FileId f = open_ro(path);
  const hid_t id = *f;
  const std::string p = "/particles/all/";
  const hsize_t nf = frames.size();
  EXPECT_EQ(shape_of(id, p + "position/value"), (std::vector<hsize_t>{nf, kN, 3}));
  EXPECT_EQ(shape_of(id, p + "velocity/value"), (std::vector<hsize_t>{nf, kN, 3}));
  EXPECT_EQ(shape_of(id, p + "image/value"), (std::vector<hsize_t>{nf, kN, 3}));
  EXPECT_EQ(shape_of(id, p + "species/value"), (std::vector<hsize_t>{nf, kN}));
  EXPECT_EQ(shape_of(id, p + "spin/value"), (std::vector<hsize_t>{nf, kN, 3}));
  EXPECT_EQ(shape_of(id, p + "le_shift_x/value"), (std::vector<hsize_t>{nf, kN}));
  EXPECT_EQ(shape_of(id, p + "box/edges/value"), (std::vector<hsize_t>{nf, 3, 3}));
  EXPECT_EQ(shape_of(id, p + "box/lees_edwards_offset/value"), (std::vector<hsize_t>{nf}));
  EXPECT_EQ(read_all<std::int64_t>(id, p + "position/step", H5T_NATIVE_INT64),
            (std::vector<std::int64_t>{0, 1, 2}));
  EXPECT_EQ(read_all<double>(id, p + "position/time", H5T_NATIVE_DOUBLE),
            (std::vector<double>{0.0, 0.25, 0.5}));

  // step and time of every element are hard links to those of position (H5MD: image, box).
  const haddr_t step_addr = address(id, p + "position/step");
  for (const char* e : {"velocity", "image", "species", "spin", "le_shift_x", "box/edges",
                        "box/lees_edwards_offset"}) {
    EXPECT_EQ(address(id, p + e + "/step"), step_addr) << e;
    EXPECT_EQ(address(id, p + e + "/time"), address(id, p + "position/time")) << e;
  }
  EXPECT_EQ(link_count(id, p + "position/step"), 8U);

  // Values of the middle frame, exactly.
  const auto pos = read_all<double>(id, p + "position/value", H5T_NATIVE_DOUBLE);
  const auto vel = read_all<double>(id, p + "velocity/value", H5T_NATIVE_DOUBLE);
  const auto spin = read_all<double>(id, p + "spin/value", H5T_NATIVE_DOUBLE);
  const auto img = read_all<std::int32_t>(id, p + "image/value", H5T_NATIVE_INT32);
  const auto spec = read_all<std::uint8_t>(id, p + "species/value", H5T_NATIVE_UINT8);
  const auto shift = read_all<double>(id, p + "le_shift_x/value", H5T_NATIVE_DOUBLE);
  const core::ParticleState& s = frames[1];
  for (std::size_t i = 0; i < kN; ++i) {
    for (int d = 0; d < 3; ++d) {
      const std::size_t k = (kN + i) * 3 + static_cast<std::size_t>(d);
      ASSERT_EQ(pos[k], s.x[i][d]);
      ASSERT_EQ(vel[k], s.v[i][d]);
      ASSERT_EQ(spin[k], s.omega[i][d]);
      ASSERT_EQ(img[k], s.image[i][d]);
    }
    ASSERT_EQ(spec[kN + i], s.species[i]);
    ASSERT_EQ(shift[kN + i], s.le_shift_x[i]);
  }

  // Box: attributes and time-dependent edges / LE offset.
  EXPECT_EQ(int_attr(id, p + "box", "dimension"), std::vector<std::int64_t>{3});
  bool fixed = false;
  EXPECT_EQ(string_attr(id, p + "box", "boundary", &fixed),
            (std::vector<std::string>{"periodic", "periodic", "periodic"}));
  EXPECT_TRUE(fixed);
  EXPECT_EQ(double_attr(id, p + "box", "shear_rate"), 1.0);
  // The edge vectors as rows; the third leans by the Lees-Edwards offset.
  EXPECT_EQ(read_all<double>(id, p + "box/edges/value", H5T_NATIVE_DOUBLE),
            (std::vector<double>{8, 0, 0, 0, 9, 0, 0,   0, 10,  //
                                 8, 0, 0, 0, 9, 0, 0.5, 0, 10,  //
                                 8, 0, 0, 0, 9, 0, 1.0, 0, 10}));
  EXPECT_EQ(read_all<double>(id, p + "box/lees_edwards_offset/value", H5T_NATIVE_DOUBLE),
            (std::vector<double>{0.0, 0.5, 1.0}));

  // The particle group is in reduced units with no unit attributes (stated in /parameters/units).
  for (const char* e : {"position/value", "position/time", "velocity/value", "spin/value",
                        "le_shift_x/value", "box/edges/value", "box/lees_edwards_offset/value"})
    EXPECT_LE(H5Aexists_by_name(id, (p + e).c_str(), "unit", H5P_DEFAULT), 0) << e;
}

TEST(H5mdWriter, Observables) {
  const ScratchDir dir;
  const std::string path = dir.file("obs.h5");
  const core::Mat3 m = asymmetric_matrix();
  write_scenario(path, frames_with_le(), m);
  const FileId f = open_ro(path);
  const hid_t id = *f;
  EXPECT_EQ(shape_of(id, "/observables/temperature/value"), std::vector<hsize_t>{3});
  EXPECT_EQ(read_all<double>(id, "/observables/temperature/value", H5T_NATIVE_DOUBLE),
            (std::vector<double>{1.0, 1.25, 1.5}));
  EXPECT_EQ(read_all<std::int64_t>(id, "/observables/temperature/step", H5T_NATIVE_INT64),
            (std::vector<std::int64_t>{0, 25, 50}));
  EXPECT_EQ(read_all<double>(id, "/observables/temperature/time", H5T_NATIVE_DOUBLE),
            (std::vector<double>{0.0, 0.25, 0.5}));
  EXPECT_EQ(shape_of(id, "/observables/stress/value"), (std::vector<hsize_t>{3, 3, 3}));
  const auto stress = read_all<double>(id, "/observables/stress/value", H5T_NATIVE_DOUBLE);
  // Row-major: value[k][i][j] = M(i, j), so the first sample reads 1..9 in order.
  EXPECT_EQ(std::vector<double>(stress.begin(), stress.begin() + 9),
            (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(string_attr(id, "/observables/stress/value", "unit"),
            std::vector<std::string>{"2.5 Pa"});
  EXPECT_EQ(shape_of(id, "/observables/mean_velocity/value"), (std::vector<hsize_t>{3, 3}));
}

TEST(H5mdWriter, ObservablesInTheirOwnFile) {
  const ScratchDir dir;
  const std::string traj = dir.file("trajectory.h5");
  const std::string obs = dir.file("observables.h5");
  H5mdOptions opt;
  opt.observables_path = obs;
  {
    H5mdWriter w(traj, make_header(), "all", opt);
    const auto frames = frames_with_le();
    w.write_frame(core::Sample{frames[0], 10, 5, true});
    w.write_observable("wall_top/P_star_az", 3, 0.5, core::Vec3(1.0, 2.0, 3.0));
    w.close();
  }
  const FileId t = open_ro(traj);
  EXPECT_GT(H5Lexists(*t, "/particles/all/position", H5P_DEFAULT), 0);
  EXPECT_LE(H5Lexists(*t, "/observables", H5P_DEFAULT), 0);
  const FileId o = open_ro(obs);
  EXPECT_LE(H5Lexists(*o, "/particles", H5P_DEFAULT), 0);
  EXPECT_GT(H5Lexists(*o, "/h5md", H5P_DEFAULT), 0);
  EXPECT_EQ(read_all<double>(*o, "/observables/wall_top/P_star_az/value", H5T_NATIVE_DOUBLE),
            (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(string_attr(*o, "/parameters", "contents"), std::vector<std::string>{"observables"});
  EXPECT_EQ(string_attr(*t, "/parameters", "contents"), std::vector<std::string>{"particles"});
  EXPECT_THROW(H5mdWriter(traj, make_header(), "all", H5mdOptions{0, traj}), std::invalid_argument);
}

TEST(H5mdWriter, OptionalElementsAbsentAndFinalFrame) {
  const ScratchDir dir;
  const std::string path = dir.file("smooth.h5");
  {
    H5mdWriter w(path, make_header(), "grains");
    core::ParticleState s = test::make_state(5, 3, false, false);
    s.time = 1.0;
    w.write_frame(core::Sample{s, 0, 0, false});
    s.time = 2.0;
    w.on_finish(core::Sample{s, 0, 0, true});  // later time: the final frame is written
    EXPECT_EQ(w.frames_written(), 2);
  }
  const FileId f = open_ro(path);
  EXPECT_TRUE(exists(*f, "/particles/grains/position"));
  EXPECT_FALSE(exists(*f, "/particles/grains/spin"));
  EXPECT_FALSE(exists(*f, "/particles/grains/le_shift_x"));
  EXPECT_EQ(read_all<double>(*f, "/particles/grains/position/time", H5T_NATIVE_DOUBLE),
            (std::vector<double>{1.0, 2.0}));
}

TEST(H5mdWriter, DeflateKeepsValuesExact) {
  const ScratchDir dir;
  const std::string path = dir.file("zip.h5");
  const core::ParticleState s = test::make_state(300, 11, true, true);
  {
    H5mdOptions opts;
    opts.deflate = 4;
    H5mdWriter w(path, make_header(), "all", opts);
    w.write_frame(core::Sample{s, 0, 0, true});
  }
  const FileId f = open_ro(path);
  const hid_t d = H5Dopen2(*f, "/particles/all/position/value", H5P_DEFAULT);
  const hid_t dcpl = H5Dget_create_plist(d);
  EXPECT_EQ(H5Pget_nfilters(dcpl), 1);  // the deflate filter is really on
  H5Pclose(dcpl);
  H5Dclose(d);
  const auto pos = read_all<double>(*f, "/particles/all/position/value", H5T_NATIVE_DOUBLE);
  ASSERT_EQ(pos.size(), 900U);
  for (std::size_t i = 0; i < 300; ++i) {
    for (int k = 0; k < 3; ++k) ASSERT_EQ(pos[3 * i + static_cast<std::size_t>(k)], s.x[i][k]);
  }
}

TEST(H5mdWriter, OnFinishWithoutFramesWritesOne) {
  const ScratchDir dir;
  const std::string path = dir.file("final_only.h5");
  {
    H5mdWriter w(path, make_header());
    const core::ParticleState s = test::make_state(4, 9, true, false);
    w.on_finish(core::Sample{s, 0, 0, true});
  }
  const FileId f = open_ro(path);
  EXPECT_EQ(shape_of(*f, "/particles/all/position/value"), (std::vector<hsize_t>{1, 4, 3}));
}

TEST(H5mdWriter, RejectsInconsistentInput) {
  const ScratchDir dir;
  H5mdWriter w(dir.file("bad.h5"), make_header());
  core::ParticleState s = test::make_state(6, 1, true, false);
  w.write_frame(core::Sample{s, 0, 0, true});
  EXPECT_THROW(w.write_frame(core::Sample{s, 0, 0, true}), std::invalid_argument);  // same time
  core::ParticleState more = test::make_state(7, 1, true, false);
  more.time = s.time + 1.0;
  EXPECT_THROW(w.write_frame(core::Sample{more, 0, 0, true}), std::invalid_argument);  // N
  core::ParticleState no_spin = test::make_state(6, 1, false, false);
  no_spin.time = s.time + 1.0;
  EXPECT_THROW(w.write_frame(core::Sample{no_spin, 0, 0, true}), std::invalid_argument);
  core::ParticleState ragged = s;
  ragged.time += 1.0;
  ragged.v.pop_back();
  EXPECT_THROW(w.write_frame(core::Sample{ragged, 0, 0, true}), std::invalid_argument);

  w.write_observable("e", 1, 1.0, 2.0);
  EXPECT_THROW(w.write_observable("e", 2, 2.0, core::Vec3(1, 2, 3)), std::invalid_argument);
  EXPECT_THROW(w.write_observable("e", 0, 0.5, 2.0), std::invalid_argument);  // goes back
  EXPECT_THROW(w.set_observable_unit("never", "m"), std::invalid_argument);
  EXPECT_THROW(H5mdWriter(dir.file("g.h5"), make_header(), "a/b"), std::invalid_argument);
}

TEST(H5mdWriter, UnitStrings) {
  EXPECT_EQ(unit_string(0.0048, "m"), "0.0048 m");
  EXPECT_EQ(unit_string(1.0, "s"), "s");
  EXPECT_EQ(unit_string(2.0, "s-1"), "2 s-1");
  EXPECT_EQ(unit_string(1e-7, "kg"), "0.0000001 kg");  // decimal fraction, never "1e-07"
}

TEST(H5mdWriter, ReadableWithH5py) {
  const std::string python = "/usr/bin/python3";
  if (!std::filesystem::exists(python)) GTEST_SKIP() << python << " not found";
  if (std::system((python + " -c 'import h5py, numpy' >/dev/null 2>&1").c_str()) != 0) {
    GTEST_SKIP() << "h5py/numpy not importable by " << python;
  }
  const ScratchDir dir;
  const std::string path = dir.file("py.h5");
  const auto frames = frames_with_le();
  write_scenario(path, frames, asymmetric_matrix());
  const std::string script = dir.file("check.py");
  std::ofstream(script) << R"(import sys
import h5py
import numpy as np
with h5py.File(sys.argv[1], "r") as f:
    assert list(f["h5md"].attrs["version"]) == [1, 1]
    assert f["h5md/creator"].attrs["name"] == b"granular"
    g = f["particles/all"]
    assert g["position/value"].shape == (3, 17, 3), g["position/value"].shape
    assert list(g["position/step"][:]) == [0, 1, 2]
    assert g["box"].attrs["dimension"] == 3
    assert [b.decode() for b in g["box"].attrs["boundary"]] == ["periodic"] * 3
    assert g["box/edges/value"].shape == (3, 3, 3)
    assert g["box/edges/value"][2, 2, 0] == 1.0
    assert np.array_equal(g["box/lees_edwards_offset/value"][:], [0.0, 0.5, 1.0])
    assert g["image/value"].dtype == np.int32 and g["species/value"].dtype == np.uint8
    assert g["velocity/step"].id == g["position/step"].id or \
        np.array_equal(g["velocity/step"][:], g["position/step"][:])
    s = f["observables/stress/value"]
    assert s.shape == (3, 3, 3) and s[0, 0, 1] == 2.0 and s[0, 1, 0] == 4.0
    assert f["parameters/scene_toml"][()].decode().startswith("version = 1")
    assert "unit" not in f["particles/all/position/value"].attrs
    assert f["parameters/units"].attrs["length_m"] == 0.0048
    print("H5PY_OK", float(g["position/value"][1, 0, 0]).hex())
)";
  const std::string cmd = python + " " + script + " " + path + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  ASSERT_NE(pipe, nullptr);
  std::string out;
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get()) != nullptr) out += buf.data();
  const int status = pclose(pipe.release());
  EXPECT_EQ(status, 0) << out;
  // h5py sees the same double bits as the writer was given.
  char hex[64];
  std::snprintf(hex, sizeof(hex), "%a", frames[1].x[0][0]);
  const double parsed = std::strtod(out.substr(out.find(' ') + 1).c_str(), nullptr);
  EXPECT_NE(out.find("H5PY_OK"), std::string::npos) << out;
  EXPECT_EQ(parsed, frames[1].x[0][0]) << out << " vs " << hex;
}

// ---- write failures -------------------------------------------------------------------------

/// Writes frames of `n` particles into an H5MD file whose writes fail (after the first frame when
/// `inject`, else because the file system fills up); returns 0 when the failure was reported
/// naming the file and the errno text, every later write was refused, close() reported the
/// incomplete file, and no HDF5 identifier was left open.
int frames_until_failure(const std::string& path, std::size_t n, bool inject) {
  std::string message;
  {
    H5mdWriter w(path, make_header());
    core::ParticleState s = test::make_state(n, 11, true, true);
    s.time = 1.0;
    w.write_frame(core::Sample{s, 0, 0, true});
    w.write_observable("T_star", 0, 1.0, 2.5);
    if (inject && !test::make_writes_fail(test::descriptor_of(path))) return 2;
    try {
      for (int k = 0; k < 10000; ++k) {
        s.time += 1.0;
        w.write_frame(core::Sample{s, 0, 0, true});
        w.write_observable("T_star", k, s.time, 2.5);
      }
      return 3;  // the failure went unnoticed
    } catch (const h5::Hdf5Error& e) {
      message = e.what();
    }
    if (message.find(path) == std::string::npos) return 4;
    if (message.find("No space left on device") == std::string::npos) return 5;
    s.time += 1.0;
    try {
      w.write_frame(core::Sample{s, 0, 0, true});
      return 6;
    } catch (const h5::Hdf5Error&) {  // NOLINT(bugprone-empty-catch): expected
    }
    try {
      w.write_observable("T_star", 1000000, s.time, 2.5);
      return 7;
    } catch (const h5::Hdf5Error&) {  // NOLINT(bugprone-empty-catch): expected
    }
    try {
      w.on_finish(core::Sample{s, 0, 0, true});
      return 8;
    } catch (const h5::Hdf5Error&) {  // NOLINT(bugprone-empty-catch): expected
    }
    try {
      w.close();
      return 9;
    } catch (const h5::Hdf5Error& e) {
      if (std::string(e.what()).find("incomplete") == std::string::npos) return 10;
    }
  }
  if (H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) != 0) return 11;
  std::fprintf(stderr, "%s\n", message.c_str());
  return 0;
}

TEST(H5mdWriter, InjectedWriteFailureIsReportedAndNothingCrashes) {
  const ScratchDir dir;
  const std::string path = dir.file("traj.h5");
  test::expect_clean_failure(
      test::run_in_child(dir.path(), [&] { return frames_until_failure(path, 200, true); }), path);
}

TEST(H5mdWriter, FullTmpfsIsReportedAndNothingCrashes) {
  const test::SmallTmpfs fs("400k");
  if (!fs.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const ScratchDir dir;
  const std::string path = fs.file("traj.h5");
  test::expect_clean_failure(
      test::run_in_child(dir.path(), [&] { return frames_until_failure(path, 200, false); }), path);
}

TEST(H5mdWriter, CloseReleasesTheFileAndRefusesLaterWrites) {
  const ScratchDir dir;
  const std::string path = dir.file("closed.h5");
  H5mdWriter w(path, make_header());
  core::ParticleState s = test::make_state(4, 5, false, false);
  w.write_frame(core::Sample{s, 0, 0, true});
  w.close();
  EXPECT_NO_THROW(w.close());
  const FileId f = open_ro(path);  // readable while the writer object still exists
  EXPECT_EQ(shape_of(*f, "/particles/all/position/value"), (std::vector<hsize_t>{1, 4, 3}));
  s.time = 1.0;
  EXPECT_THROW(w.write_frame(core::Sample{s, 0, 0, true}), std::logic_error);
  EXPECT_THROW(w.write_observable("x", 0, 0.0, 1.0), std::logic_error);
}

}  // namespace
}  // namespace granular::io
