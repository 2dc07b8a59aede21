/// @file particle_file.cpp
#include "sim/io/particle_file.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace granular::io {
namespace {

[[noreturn]] void fail(const std::string& path, std::size_t line, const std::string& what) {
  throw std::runtime_error(path + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
}

std::vector<std::string> split(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

bool parse_double(const std::string& s, double& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(out);
}

bool parse_long(const std::string& s, long& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

double number(const std::string& path, std::size_t line, const std::string& s, const std::string& what) {
  double v = 0.0;
  if (!parse_double(s, v)) fail(path, line, what + ": '" + s + "' is not a finite number");
  return v;
}

long integer(const std::string& path, std::size_t line, const std::string& s, const std::string& what) {
  long v = 0;
  if (!parse_long(s, v)) fail(path, line, what + ": '" + s + "' is not an integer");
  return v;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

/// key=value pairs of an extended XYZ comment line; values may be "quoted" (or {braced}).
std::map<std::string, std::string> comment_keys(const std::string& path, std::size_t line,
                                                const std::string& c) {
  std::map<std::string, std::string> keys;
  std::size_t i = 0;
  while (i < c.size()) {
    while (i < c.size() && std::isspace(static_cast<unsigned char>(c[i]))) ++i;
    if (i >= c.size()) break;
    std::size_t k = i;
    while (k < c.size() && c[k] != '=' && !std::isspace(static_cast<unsigned char>(c[k]))) ++k;
    const std::string key = c.substr(i, k - i);
    if (k >= c.size() || c[k] != '=') {  // a bare flag
      keys.insert_or_assign(lower(key), std::string(1, 'T'));
      i = k;
      continue;
    }
    ++k;
    std::string value;
    if (k < c.size() && (c[k] == '"' || c[k] == '{')) {
      const char close = c[k] == '"' ? '"' : '}';
      const std::size_t end = c.find(close, k + 1);
      if (end == std::string::npos) fail(path, line, "unterminated value of key '" + key + "'");
      value = c.substr(k + 1, end - k - 1);
      i = end + 1;
    } else {
      std::size_t end = k;
      while (end < c.size() && !std::isspace(static_cast<unsigned char>(c[end]))) ++end;
      value = c.substr(k, end - k);
      i = end;
    }
    keys[lower(key)] = value;
  }
  return keys;
}

/// The cell of shear along x with gradient z: rows a = (Lx, 0, 0), b = (0, Ly, 0), c = (xz, 0, Lz).
void set_cell(ParticleFile& f, std::size_t line, const std::vector<double>& m) {
  const double lx = m[0], ly = m[4], lz = m[8];
  const double scale = std::max({std::abs(lx), std::abs(ly), std::abs(lz)});
  const double tol = 1e-12 * scale;
  const bool shape = std::abs(m[1]) <= tol && std::abs(m[2]) <= tol && std::abs(m[3]) <= tol &&
                     std::abs(m[5]) <= tol && std::abs(m[7]) <= tol;
  if (!shape)
    fail(f.path, line,
         "the cell must be a = (Lx, 0, 0), b = (0, Ly, 0), c = (xz, 0, Lz) (shear along x, gradient "
         "z); this one has other tilts");
  if (!(lx > 0.0 && ly > 0.0 && lz > 0.0)) fail(f.path, line, "the cell's edges must be positive");
  f.length = core::Vec3(lx, ly, lz);
  f.tilt_xz = m[6];
}

struct Column {
  std::string name;
  char type = 'R';
  int count = 1;
  int first = 0;  ///< index of its first field on a particle line
};

void read_extxyz_frame(std::istream& in, ParticleFile& f, std::size_t& line, std::size_t n) {
  std::string comment;
  if (!std::getline(in, comment)) fail(f.path, line + 1, "the comment line is missing");
  ++line;
  const auto keys = comment_keys(f.path, line, comment);
  const auto lattice = keys.find("lattice");
  if (lattice == keys.end())
    fail(f.path, line, "no Lattice=\"...\" on the comment line: a periodic cell is required");
  const std::vector<std::string> cell = split(lattice->second);
  if (cell.size() != 9) fail(f.path, line, "Lattice must hold 9 numbers (three cell vectors)");
  std::vector<double> m(9);
  for (int k = 0; k < 9; ++k) m[k] = number(f.path, line, cell[k], "Lattice");
  set_cell(f, line, m);
  f.lo = core::Vec3::Zero();
  if (const auto o = keys.find("origin"); o != keys.end()) {
    const std::vector<std::string> w = split(o->second);
    if (w.size() != 3) fail(f.path, line, "Origin must hold 3 numbers");
    for (int d = 0; d < 3; ++d) f.lo[d] = number(f.path, line, w[d], "Origin");
  }
  f.length_unit = keys.count("length_unit") ? keys.at("length_unit") : "";
  f.time_unit = keys.count("time_unit") ? keys.at("time_unit") : "";

  const std::string props = keys.count("properties") ? keys.at("properties") : "species:S:1:pos:R:3";
  std::vector<Column> cols;
  int field = 0;
  for (std::size_t p = 0;;) {
    std::array<std::string, 3> part;
    for (auto& s : part) {
      const std::size_t q = props.find(':', p);
      s = props.substr(p, q == std::string::npos ? std::string::npos : q - p);
      p = q == std::string::npos ? props.size() + 1 : q + 1;
    }
    long count = 0;
    if (part[1].size() != 1 || std::string("RISL").find(part[1][0]) == std::string::npos ||
        !parse_long(part[2], count) || count < 1)
      fail(f.path, line, "Properties: '" + part[0] + ":" + part[1] + ":" + part[2] +
                             "' is not name:R|I|S|L:count");
    cols.push_back({lower(part[0]), part[1][0], static_cast<int>(count), field});
    field += static_cast<int>(count);
    if (p > props.size()) break;
  }
  const auto find = [&](std::initializer_list<const char*> names, char type, int count) -> const Column* {
    for (const char* want : names)
      for (const Column& c : cols)
        if (c.name == want) {
          if (c.type != type || c.count != count)
            fail(f.path, line, "Properties: column '" + c.name + "' must be " + std::string(1, type) +
                                   ":" + std::to_string(count));
          return &c;
        }
    return nullptr;
  };
  const Column* pos = find({"pos", "positions"}, 'R', 3);
  if (pos == nullptr) fail(f.path, line, "Properties has no pos:R:3 column");
  const Column* velo = find({"velo", "vel", "velocities"}, 'R', 3);
  const Column* omega = find({"omega", "angular_velocity", "angular_velocities"}, 'R', 3);
  const Column* radius = find({"radius"}, 'R', 1);
  const Column* diameter = find({"diameter"}, 'R', 1);
  const Column* type = find({"type"}, 'I', 1);
  for (const Column& c : cols)
    if (c.name == "momenta" && velo == nullptr)
      fail(f.path, line, "the file has momenta but no velocities: store them as an array named "
                         "'velo' (m/s or the reduced unit)");

  f.x.assign(n, core::Vec3::Zero());
  f.v.assign(velo ? n : 0, core::Vec3::Zero());
  f.omega.assign(omega ? n : 0, core::Vec3::Zero());
  f.diameter.assign(radius || diameter ? n : 0, 0.0);
  f.type.assign(type ? n : 0, 0);
  std::string text;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::getline(in, text))
      fail(f.path, line + 1, "the frame ends after " + std::to_string(i) + " of " + std::to_string(n) + " particles");
    ++line;
    const std::vector<std::string> w = split(text);
    if (static_cast<int>(w.size()) < field)
      fail(f.path, line, "expected " + std::to_string(field) + " fields (Properties), found " + std::to_string(w.size()));
    const auto vec = [&](const Column* c) {
      core::Vec3 r;
      for (int d = 0; d < 3; ++d) r[d] = number(f.path, line, w[c->first + d], c->name);
      return r;
    };
    f.x[i] = vec(pos);
    if (velo) f.v[i] = vec(velo);
    if (omega) f.omega[i] = vec(omega);
    if (radius) f.diameter[i] = 2.0 * number(f.path, line, w[radius->first], "radius");
    if (diameter) f.diameter[i] = number(f.path, line, w[diameter->first], "diameter");
    if (type) f.type[i] = static_cast<int>(integer(f.path, line, w[type->first], "type"));
  }
}

/// A data-file line begins a section (Atoms, Velocities, Masses, ...) when its first word
/// starts with a letter; data lines start with a number.
bool is_section(const std::string& text) {
  const std::vector<std::string> w = split(text);
  return !w.empty() && std::isalpha(static_cast<unsigned char>(w[0][0]));
}

/// The row of atom `id_text` (ids 1..count), marked in `seen`; a bad or repeated id is an error.
std::size_t atom_row(const std::string& path, std::size_t line, const std::string& id_text, std::size_t count,
                     std::vector<bool>& seen) {
  const long id = integer(path, line, id_text, "atom id");
  if (id < 1 || id > static_cast<long>(count))
    fail(path, line, "atom id " + id_text + " is outside 1.." + std::to_string(count));
  const auto i = static_cast<std::size_t>(id - 1);
  if (seen[i]) fail(path, line, "atom id " + id_text + " appears twice");
  seen[i] = true;
  return i;
}

}  // namespace

std::string particle_file_format(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : lower(path.substr(dot + 1));
  if (ext == "xyz" || ext == "extxyz") return "extxyz";
  if (ext == "data" || ext == "lmp" || ext == "lammps") return "lammps-data";
  if (ext == "h5") return "checkpoint";
  return "";
}

ParticleFile read_extxyz(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, 0, "cannot open the file");
  ParticleFile f;
  f.path = path;
  f.format = "extxyz";
  std::size_t line = 0;
  bool any = false;
  std::string text;
  while (std::getline(in, text)) {
    ++line;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> w = split(text);
    long n = 0;
    if (w.size() != 1 || !parse_long(w[0], n) || n < 1)
      fail(path, line, "expected the particle count of a frame, found '" + text + "'");
    read_extxyz_frame(in, f, line, static_cast<std::size_t>(n));  // later frames replace it
    any = true;
  }
  if (!any) fail(path, 0, "the file holds no frame");
  return f;
}

ParticleFile read_lammps_data(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, 0, "cannot open the file");
  ParticleFile f;
  f.path = path;
  f.format = "lammps-data";
  f.type_base = 1;
  std::vector<std::pair<std::size_t, std::string>> lines;  // (line number, text without comment)
  std::vector<std::string> comments;
  std::string text;
  std::size_t number_of_line = 0;
  std::getline(in, text);  // the title line
  ++number_of_line;
  while (std::getline(in, text)) {
    ++number_of_line;
    std::string comment;
    if (const auto hash = text.find('#'); hash != std::string::npos) {
      comment = text.substr(hash + 1);
      text = text.substr(0, hash);
    }
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    lines.emplace_back(number_of_line, text);
    comments.push_back(comment);
  }
  long n = -1;
  std::array<bool, 3> have{false, false, false};
  std::size_t k = 0;
  // Header: until the first section keyword (a line that starts with a letter).
  for (; k < lines.size(); ++k) {
    const auto& [ln, t] = lines[k];
    const std::vector<std::string> w = split(t);
    if (is_section(t)) break;
    int axis = -1;  // "xlo xhi", "ylo yhi", "zlo zhi"
    for (int d = 0; d < 3; ++d) {
      const std::string a(1, "xyz"[d]);
      if (w.size() == 4 && w[2] == a + "lo" && w[3] == a + "hi") axis = d;
    }
    if (w.size() == 2 && w[1] == "atoms") {
      n = integer(path, ln, w[0], "atoms");
    } else if (axis >= 0) {
      f.lo[axis] = number(path, ln, w[0], w[2]);
      f.length[axis] = number(path, ln, w[1], w[3]) - f.lo[axis];
      have[static_cast<std::size_t>(axis)] = true;
    } else if (w.size() == 6 && w[3] == "xy" && w[4] == "xz" && w[5] == "yz") {
      const double xy = number(path, ln, w[0], "xy"), yz = number(path, ln, w[2], "yz");
      f.tilt_xz = number(path, ln, w[1], "xz");
      if (xy != 0.0 || yz != 0.0)
        fail(path, ln, "tilts xy and yz must be 0 (shear along x with gradient z: only xz)");
    }
  }
  if (n < 1) fail(path, 0, "the header gives no 'N atoms' line");
  if (!have[0] || !have[1] || !have[2]) fail(path, 0, "the header must give xlo xhi, ylo yhi and zlo zhi");
  if (!(f.length[0] > 0.0 && f.length[1] > 0.0 && f.length[2] > 0.0)) fail(path, 0, "the box edges must be positive");
  const auto count = static_cast<std::size_t>(n);
  f.x.assign(count, core::Vec3::Zero());
  std::vector<bool> seen(count, false), seen_v(count, false);
  bool atoms = false;
  while (k < lines.size()) {
    const auto& [ln, t] = lines[k];
    const std::vector<std::string> head = split(t);
    const std::string section = head[0];
    const std::vector<std::string> cw = split(comments[k]);
    const std::string style = cw.empty() ? "" : lower(cw[0]);
    ++k;
    const std::size_t first = k;
    while (k < lines.size() && !is_section(lines[k].second)) ++k;
    if ((section == "Atoms" || section == "Velocities") && k - first != count)
      fail(path, ln, "the " + section + " section holds " + std::to_string(k - first) + " lines, the header " +
                         std::to_string(count) + " atoms");
    if (section == "Atoms") {
      atoms = true;
      for (std::size_t r = first; r < k; ++r) {
        const auto& [rl, rt] = lines[r];
        const std::vector<std::string> w = split(rt);
        const bool sphere = style == "sphere" || (style.empty() && (w.size() == 7 || w.size() == 10));
        const bool atomic = style == "atomic" || (style.empty() && (w.size() == 5 || w.size() == 8));
        if (!sphere && !atomic)
          fail(path, rl, "atom style " + (style.empty() ? std::string("unknown") : "'" + style + "'") +
                             ": only sphere (id type diameter density x y z) and atomic (id type x y z) are read");
        const std::size_t want = sphere ? 7 : 5;
        if (w.size() != want && w.size() != want + 3)
          fail(path, rl, std::string(sphere ? "sphere" : "atomic") + " atoms have " + std::to_string(want) + " columns (or " + std::to_string(want + 3) + " with image flags), found " + std::to_string(w.size()));
        const std::size_t i = atom_row(path, rl, w[0], count, seen);
        if (f.type.empty()) f.type.assign(count, 0);
        f.type[i] = static_cast<int>(integer(path, rl, w[1], "atom type"));
        const std::size_t xcol = sphere ? 4 : 2;
        if (sphere) {
          if (f.diameter.empty()) f.diameter.assign(count, 0.0);
          f.diameter[i] = number(path, rl, w[2], "diameter");
        }
        for (int d = 0; d < 3; ++d) f.x[i][d] = number(path, rl, w[xcol + d], "position");
      }
    } else if (section == "Velocities") {
      for (std::size_t r = first; r < k; ++r) {
        const auto& [rl, rt] = lines[r];
        const std::vector<std::string> w = split(rt);
        if (w.size() != 4 && w.size() != 7)
          fail(path, rl, "velocities have 4 columns (id vx vy vz) or 7 (and wx wy wz), found " + std::to_string(w.size()));
        const std::size_t i = atom_row(path, rl, w[0], count, seen_v);
        if (f.v.empty()) f.v.assign(count, core::Vec3::Zero());
        for (int d = 0; d < 3; ++d) f.v[i][d] = number(path, rl, w[1 + d], "velocity");
        if (w.size() == 7) {
          if (f.omega.empty()) f.omega.assign(count, core::Vec3::Zero());
          for (int d = 0; d < 3; ++d) f.omega[i][d] = number(path, rl, w[4 + d], "angular velocity");
        }
      }
    }
    // Masses, Pair Coeffs, Bonds, ...: skipped.
  }
  if (!atoms) fail(path, 0, "the file has no Atoms section");
  return f;
}

}  // namespace granular::io
