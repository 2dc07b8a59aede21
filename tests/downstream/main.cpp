/// @file main.cpp
/// Downstream use of the installed toolkit: one theory value and one call into the simulation
/// libraries. Prints "T*_LSJC <value>" (shortest round-trip form) and the reduced time unit.
#include <charconv>
#include <cstdio>
#include <cstdlib>

#include "sim/io/h5md_writer.hpp"
#include "theory/radial_distribution.hpp"
#include "theory/simple_shear.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: downstream PHI E\n");
    return 2;
  }
  const double phi = std::strtod(argv[1], nullptr);
  const double e = std::strtod(argv[2], nullptr);
  const double t = granular::theory::lsjc_temperature(phi, e, granular::theory::RadialDistribution{});
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, t);
  *r.ptr = '\0';
  std::printf("T*_LSJC %s\n", buf);
  std::printf("time unit %s\n", granular::io::unit_string(0.5, "s").c_str());
  return 0;
}
