// Tier T0 (unit): the text frames for viewers (sim/io/frame_export.hpp). The full round trip
// through ASE is tests/io/test_frame_export.py.
#include "sim/io/frame_export.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <string>

namespace granular::io {
namespace {

core::ParticleState two_grains() {
  core::ParticleState s;
  s.time = 1.25;
  s.box.length = core::Vec3(4.0, 5.0, 6.0);
  s.box.shear_rate = 1.0;
  s.x = {core::Vec3(0.1, 0.2, 0.3), core::Vec3(-1.5, 2.0, -2.5)};
  s.v = {core::Vec3(1, 2, 3), core::Vec3(-1, -2, -3)};
  s.image = {core::Int3(0, 0, 0), core::Int3(1, 0, -1)};
  s.le_shift_x = {0.0, 0.5};
  s.species = {0, 1};
  return s;
}

TEST(FrameExport, TiltIsTheLeesEdwardsOffsetFolded) {
  core::Box b;
  b.length = core::Vec3(4.0, 4.0, 4.0);
  b.shear_rate = 1.0;
  b.le_offset = 1.0;
  EXPECT_EQ(export_tilt(b), 1.0);
  b.le_offset = 3.0;  // beyond Lx/2: the same lattice with the tilt -1
  EXPECT_EQ(export_tilt(b), -1.0);
  b.le_offset = 2.0;  // Lx/2 folds to -Lx/2
  EXPECT_EQ(export_tilt(b), -2.0);
  b.bounded = true;
  EXPECT_EQ(export_tilt(b), 0.0);
}

TEST(FrameExport, ExtxyzAndDumpCarryEveryGrainAndTheBox) {
  core::ParticleState s = two_grains();
  s.box.le_offset = 3.0;
  ExportOptions o;
  o.unwrapped = true;
  o.step = 42;
  o.length_unit = "0.005 m";
  std::ostringstream xyz;
  write_extxyz_frame(xyz, s, o);
  const std::string t = xyz.str();
  EXPECT_EQ(t.rfind("2\nLattice=\"4 0 0 0 5 0 -1 0 6\" Origin=\"-2 -2.5 -3\"", 0), 0u) << t;
  EXPECT_NE(t.find("pbc=\"T T T\""), std::string::npos);
  EXPECT_NE(t.find("length_unit=\"0.005 m\""), std::string::npos);
  // Unwrapped: x + image L + le_shift = -1.5 + 4 + 0.5, z - 6.
  EXPECT_NE(t.find("\nX 3 2 -8.5 -1 -2 -3 0.5 1\n"), std::string::npos) << t;
  std::ostringstream dump;
  write_lammps_dump_frame(dump, s, o);
  const std::string d = dump.str();
  EXPECT_EQ(d.rfind("ITEM: TIMESTEP\n42\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS xy xz yz pp pp pp\n"
                    "-3 2 0\n-2.5 2.5 -1\n-3 3 0\nITEM: ATOMS id type xu yu zu vx vy vz radius\n"
                    "1 1 0.1 0.2 0.3 1 2 3 0.5\n2 2 3 2 -8.5 -1 -2 -3 0.5\n", 0),
            0u) << d;
}

TEST(FrameExport, BadInputIsRefused) {
  EXPECT_THROW((void)parse_export_format("pdb"), std::invalid_argument);
  core::ParticleState s = two_grains();
  s.species.pop_back();
  std::ostringstream out;
  EXPECT_THROW(write_extxyz_frame(out, s, {}), std::invalid_argument);
  s = two_grains();
  s.image.clear();
  ExportOptions o;
  o.unwrapped = true;
  EXPECT_THROW(write_lammps_dump_frame(out, s, o), std::invalid_argument);
}

}  // namespace
}  // namespace granular::io
