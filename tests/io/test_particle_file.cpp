// Tier T0 (unit): reading particle states of other codes (sim/io/particle_file.hpp). Files written
// by ASE and by LAMMPS's write_data, end to end through `granular run`, are
// tests/io/test_particle_import.py.
#include "sim/io/particle_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "tests/io/io_test_util.hpp"

namespace granular::io {
namespace {

std::string write(const test::ScratchDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.file(name);
  std::ofstream(path) << text;
  return path;
}

/// The message of the std::runtime_error that `f` throws ("" if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

const char* kData =
    "LAMMPS data file via write_data\n\n2 atoms\n1 atom types\n\n"
    "-1 3 xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n0 1.5 0 xy xz yz\n\n"
    "Masses\n\n1 1.0\n\n"
    "Atoms # sphere\n\n2 1 1.0 1.9 2.5 1.0 2.0 0 0 1\n1 2 1.0 1.9 0.5 4.0 3.0 0 0 0\n\n"
    "Velocities\n\n1 1 2 3 4 5 6\n2 -1 -2 -3 0 0 0\n";

TEST(ParticleFile, LammpsDataSphereByIdWithTilt) {
  const test::ScratchDir dir;
  const ParticleFile f = read_lammps_data(write(dir, "s.data", kData));
  ASSERT_EQ(f.x.size(), 2u);
  EXPECT_EQ(f.lo, core::Vec3(-1, 0, 0));
  EXPECT_EQ(f.length, core::Vec3(4, 5, 6));
  EXPECT_EQ(f.tilt_xz, 1.5);
  EXPECT_EQ(f.x[0], core::Vec3(0.5, 4.0, 3.0));  // id 1 first
  EXPECT_EQ(f.x[1], core::Vec3(2.5, 1.0, 2.0));
  EXPECT_EQ(f.type, (std::vector<int>{2, 1}));
  EXPECT_EQ(f.type_base, 1);
  EXPECT_EQ(f.diameter, (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(f.v[1], core::Vec3(-1, -2, -3));
  EXPECT_EQ(f.omega[0], core::Vec3(4, 5, 6));
}

TEST(ParticleFile, LammpsDataAtomicWithoutVelocities) {
  const test::ScratchDir dir;
  const ParticleFile f = read_lammps_data(write(
      dir, "a.data", "title\n1 atoms\n0 2 xlo xhi\n0 2 ylo yhi\n0 2 zlo zhi\nAtoms\n\n1 1 0.5 0.5 0.5\n"));
  EXPECT_EQ(f.x[0], core::Vec3(0.5, 0.5, 0.5));
  EXPECT_TRUE(f.v.empty());
  EXPECT_TRUE(f.diameter.empty());
  EXPECT_EQ(f.tilt_xz, 0.0);
}

TEST(ParticleFile, LammpsDataErrorsNameTheLine) {
  const test::ScratchDir dir;
  std::string bad = kData;
  bad.replace(bad.find("0 1.5 0 xy"), 10, "0.5 1.5 0 xy");
  EXPECT_NE(error_of([&] { (void)read_lammps_data(write(dir, "t.data", bad)); }).find(":9: tilts xy and yz must be 0"),
            std::string::npos);
  bad = kData;
  bad.replace(bad.find("1 2 1.0 1.9"), 1, "2");
  EXPECT_NE(error_of([&] { (void)read_lammps_data(write(dir, "d.data", bad)); }).find("atom id 2 appears twice"),
            std::string::npos);
  bad = kData;
  bad.replace(bad.find("# sphere"), 8, "# full");
  EXPECT_NE(error_of([&] { (void)read_lammps_data(write(dir, "f.data", bad)); }).find("atom style 'full'"),
            std::string::npos);
  bad = kData;
  bad.replace(bad.find("2 atoms"), 7, "3 atoms");
  EXPECT_NE(error_of([&] { (void)read_lammps_data(write(dir, "n.data", bad)); }).find("holds 2 lines, the header 3 atoms"),
            std::string::npos);
}

TEST(ParticleFile, ExtxyzLastFrameColumnsAndUnits) {
  const test::ScratchDir dir;
  const std::string frame =
      "2\nLattice=\"4 0 0 0 5 0 -1 0 6\" Origin=\"-2 -2.5 -3\" "
      "Properties=species:S:1:pos:R:3:velo:R:3:omega:R:3:radius:R:1:type:I:1 pbc=\"T T T\" "
      "length_unit=\"0.0048 m\" time_unit=\"0.5 s\"\n"
      "X 0.1 0.2 0.3 1 2 3 4 5 6 0.5 1\nX -1 -1 -1 0 0 0 0 0 0 0.5 0\n";
  std::string second = frame;
  second.replace(second.find("X 0.1 0.2"), 9, "X 0.7 0.2");
  const ParticleFile f = read_extxyz(write(dir, "f.xyz", frame + second));
  EXPECT_EQ(f.x[0], core::Vec3(0.7, 0.2, 0.3));  // the last frame
  EXPECT_EQ(f.lo, core::Vec3(-2, -2.5, -3));
  EXPECT_EQ(f.length, core::Vec3(4, 5, 6));
  EXPECT_EQ(f.tilt_xz, -1.0);
  EXPECT_EQ(f.v[0], core::Vec3(1, 2, 3));
  EXPECT_EQ(f.omega[0], core::Vec3(4, 5, 6));
  EXPECT_EQ(f.diameter[1], 1.0);
  EXPECT_EQ(f.type, (std::vector<int>{1, 0}));
  EXPECT_EQ(f.length_unit, "0.0048 m");
  EXPECT_EQ(f.time_unit, "0.5 s");
}

TEST(ParticleFile, ExtxyzErrors) {
  const test::ScratchDir dir;
  EXPECT_NE(error_of([&] { (void)read_extxyz(write(dir, "a.xyz", "1\nProperties=species:S:1:pos:R:3\nX 0 0 0\n")); })
                .find("no Lattice"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              (void)read_extxyz(write(dir, "b.xyz", "1\nLattice=\"4 1 0 0 5 0 0 0 6\"\nX 0 0 0\n"));
            }).find("the cell must be a = (Lx, 0, 0)"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              (void)read_extxyz(write(dir, "c.xyz", "2\nLattice=\"4 0 0 0 5 0 0 0 6\"\nX 0 0 0\n"));
            }).find("the frame ends after 1 of 2 particles"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              (void)read_extxyz(write(dir, "d.xyz",
                                      "1\nLattice=\"4 0 0 0 5 0 0 0 6\" Properties=species:S:1:pos:R:3:momenta:R:3\n"
                                      "X 0 0 0 1 1 1\n"));
            }).find("momenta but no velocities"),
            std::string::npos);
}

TEST(ParticleFile, FormatFromTheExtension) {
  EXPECT_EQ(particle_file_format("a/b.XYZ"), "extxyz");
  EXPECT_EQ(particle_file_format("s.extxyz"), "extxyz");
  EXPECT_EQ(particle_file_format("in.data"), "lammps-data");
  EXPECT_EQ(particle_file_format("run/checkpoint.h5"), "checkpoint");
  EXPECT_EQ(particle_file_format("state.txt"), "");
}

}  // namespace
}  // namespace granular::io
