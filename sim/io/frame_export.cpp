#include "sim/io/frame_export.hpp"

#include <algorithm>
#include <charconv>
#include <stdexcept>

#include "sim/core/observables/periodic_geometry.hpp"

namespace granular::io {
namespace {

/// Shortest form that reads back as the same double.
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

core::Vec3 position(const core::ParticleState& s, std::size_t i, bool unwrapped) {
  return unwrapped ? s.unwrapped(i) : s.x[i];
}

void check(const core::ParticleState& s, const ExportOptions& o) {
  const std::size_t n = s.size();
  if (s.v.size() != n || s.species.size() != n || (!s.omega.empty() && s.omega.size() != n))
    throw std::invalid_argument("frame export: the state's arrays differ in length");
  if (o.unwrapped && s.image.size() != n)
    throw std::invalid_argument("frame export: unwrapped positions need the image counters");
}

}  // namespace

ExportFormat parse_export_format(const std::string& name) {
  if (name == "extxyz") return ExportFormat::kExtxyz;
  if (name == "lammps-dump") return ExportFormat::kLammpsDump;
  throw std::invalid_argument("export format '" + name + "': allowed values are extxyz, lammps-dump");
}

double export_tilt(const core::Box& box) {
  if (box.bounded || box.shear_rate == 0.0) return 0.0;
  return core::observables::wrap_centred(box.le_offset, box.length[0]);
}

void write_extxyz_frame(std::ostream& out, const core::ParticleState& s, const ExportOptions& o) {
  check(s, o);
  const core::Vec3& L = s.box.length;
  const bool spins = !s.omega.empty();
  out << s.size() << "\n";
  out << "Lattice=\"" << num(L[0]) << " 0 0 0 " << num(L[1]) << " 0 " << num(export_tilt(s.box))
      << " 0 " << num(L[2]) << "\" Origin=\"" << num(-0.5 * L[0]) << " " << num(-0.5 * L[1]) << " "
      << num(-0.5 * L[2]) << "\" Properties=species:S:1:pos:R:3:velo:R:3"
      << (spins ? ":omega:R:3" : "") << ":radius:R:1:type:I:1 Time=" << num(s.time) << " pbc=\"T T "
      << (s.box.bounded ? "F" : "T") << "\" positions=\"" << (o.unwrapped ? "unwrapped" : "wrapped")
      << "\"";
  if (!o.length_unit.empty()) out << " length_unit=\"" << o.length_unit << "\"";
  if (!o.time_unit.empty()) out << " time_unit=\"" << o.time_unit << "\"";
  out << "\n";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const core::Vec3 x = position(s, i, o.unwrapped);
    out << "X " << num(x[0]) << " " << num(x[1]) << " " << num(x[2]) << " " << num(s.v[i][0]) << " "
        << num(s.v[i][1]) << " " << num(s.v[i][2]);
    if (spins) out << " " << num(s.omega[i][0]) << " " << num(s.omega[i][1]) << " " << num(s.omega[i][2]);
    out << " 0.5 " << static_cast<int>(s.species[i]) << "\n";
  }
  if (!out) throw std::runtime_error("frame export: write failed");
}

void write_lammps_dump_frame(std::ostream& out, const core::ParticleState& s, const ExportOptions& o) {
  check(s, o);
  const core::Vec3& L = s.box.length;
  const bool spins = !s.omega.empty();
  const double tilt = export_tilt(s.box);
  const bool triclinic = !s.box.bounded && s.box.shear_rate != 0.0;
  out << "ITEM: TIMESTEP\n" << o.step << "\nITEM: NUMBER OF ATOMS\n" << s.size() << "\n";
  const char* bounds = s.box.bounded ? "pp pp ff" : "pp pp pp";
  if (triclinic) {
    // LAMMPS's bounding box of the tilted cell: xlo_bound = xlo + min(0, xy, xz, xy + xz).
    out << "ITEM: BOX BOUNDS xy xz yz " << bounds << "\n"
        << num(-0.5 * L[0] + std::min(0.0, tilt)) << " " << num(0.5 * L[0] + std::max(0.0, tilt))
        << " 0\n"
        << num(-0.5 * L[1]) << " " << num(0.5 * L[1]) << " " << num(tilt) << "\n"
        << num(-0.5 * L[2]) << " " << num(0.5 * L[2]) << " 0\n";
  } else {
    out << "ITEM: BOX BOUNDS " << bounds << "\n";
    for (int d = 0; d < 3; ++d) out << num(-0.5 * L[d]) << " " << num(0.5 * L[d]) << "\n";
  }
  out << "ITEM: ATOMS id type " << (o.unwrapped ? "xu yu zu" : "x y z") << " vx vy vz"
      << (spins ? " omegax omegay omegaz" : "") << " radius\n";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const core::Vec3 x = position(s, i, o.unwrapped);
    out << i + 1 << " " << static_cast<int>(s.species[i]) + 1 << " " << num(x[0]) << " " << num(x[1])
        << " " << num(x[2]) << " " << num(s.v[i][0]) << " " << num(s.v[i][1]) << " " << num(s.v[i][2]);
    if (spins) out << " " << num(s.omega[i][0]) << " " << num(s.omega[i][1]) << " " << num(s.omega[i][2]);
    out << " 0.5\n";
  }
  if (!out) throw std::runtime_error("frame export: write failed");
}

}  // namespace granular::io
