#include "theory/radial_distribution.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "theory/detail/checks.hpp"

namespace granular::theory {
namespace {

constexpr double kTorquatoFreezing = 0.49;
constexpr double kCarnahanStarlingLimit = 0.6;
constexpr double kMaAhmadiExponent = 0.67802;
constexpr double kChialvoSundaresanCoefficient = 0.58;

double cs_value(double phi) { return (1.0 - 0.5 * phi) / std::pow(1.0 - phi, 3); }
double cs_slope(double phi) { return (2.5 - phi) / std::pow(1.0 - phi, 4); }

std::string normalise(std::string_view name) {
  std::string out;
  for (char c : name) {
    const auto lower = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    out.push_back(lower == '_' ? '-' : lower);
  }
  return out;
}

double packing_parameter(const RadialDistribution& closure, std::string_view function) {
  if (closure.model == G0Model::carnahan_starling) {
    if (!std::isnan(closure.packing_limit)) {
      detail::throw_invalid(function, "carnahan-starling has no packing-limit parameter (got " +
                                          detail::format_number(closure.packing_limit) + ")");
    }
    return kCarnahanStarlingLimit;
  }
  const double p = std::isnan(closure.packing_limit) ? g0_default_packing_limit(closure.model)
                                                     : closure.packing_limit;
  const double lower = closure.model == G0Model::torquato ? kTorquatoFreezing : 0.0;
  detail::require_open(function, "packing limit of " + g0_model_name(closure.model), p, lower, 1.0);
  return p;
}

void check_phi(const RadialDistribution& closure, double phi, std::string_view function) {
  detail::require_finite(function, "solid fraction phi", phi);
  const double limit = g0_phi_limit(closure);
  if (!(phi >= 0.0 && phi < limit)) {
    detail::throw_invalid(function, "solid fraction phi = " + detail::format_number(phi) +
                                        " outside the range [0, " + detail::format_number(limit) +
                                        ") of the " + g0_model_name(closure.model) + " closure");
  }
}

}  // namespace

G0Model parse_g0_model(std::string_view name) {
  const std::string n = normalise(name);
  if (n == "carnahan-starling" || n == "cs") return G0Model::carnahan_starling;
  if (n == "lun-savage" || n == "ls") return G0Model::lun_savage;
  if (n == "torquato") return G0Model::torquato;
  if (n == "ma-ahmadi") return G0Model::ma_ahmadi;
  if (n == "chialvo-sundaresan") return G0Model::chialvo_sundaresan;
  if (n == "seed" || n == "gc") return G0Model::seed;
  std::string valid;
  for (const auto& v : g0_model_names()) valid += (valid.empty() ? "" : ", ") + v;
  detail::throw_invalid("parse_g0_model",
                        "unknown g0 model '" + std::string(name) + "' (valid: " + valid + ")");
}

std::string g0_model_name(G0Model model) {
  switch (model) {
    case G0Model::carnahan_starling:
      return "carnahan-starling";
    case G0Model::lun_savage:
      return "lun-savage";
    case G0Model::torquato:
      return "torquato";
    case G0Model::ma_ahmadi:
      return "ma-ahmadi";
    case G0Model::chialvo_sundaresan:
      return "chialvo-sundaresan";
    case G0Model::seed:
      return "seed";
  }
  return "unknown";
}

std::vector<std::string> g0_model_names() {
  return {"carnahan-starling", "lun-savage", "torquato", "ma-ahmadi", "chialvo-sundaresan", "seed"};
}

double g0_default_packing_limit(G0Model model) {
  switch (model) {
    case G0Model::carnahan_starling:
      return std::numeric_limits<double>::quiet_NaN();
    case G0Model::lun_savage:
      return 0.64;
    case G0Model::torquato:
      return 0.64;
    case G0Model::ma_ahmadi:
      return 0.64356;
    case G0Model::chialvo_sundaresan:
      return 0.64;
    case G0Model::seed:
      return 0.65;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double g0_phi_limit(const RadialDistribution& closure) {
  return packing_parameter(closure, "g0_phi_limit");
}

double g0(const RadialDistribution& closure, double phi) {
  constexpr std::string_view kFunction = "g0";
  check_phi(closure, phi, kFunction);
  const double p = packing_parameter(closure, kFunction);
  switch (closure.model) {
    case G0Model::carnahan_starling:
      return cs_value(phi);
    case G0Model::lun_savage:
      return std::pow(1.0 - phi / p, -2.5 * p);
    case G0Model::torquato:
      if (phi <= kTorquatoFreezing) return cs_value(phi);
      return cs_value(kTorquatoFreezing) * (p - kTorquatoFreezing) / (p - phi);
    case G0Model::ma_ahmadi: {
      const double numerator = 1.0 + phi * (2.5 + phi * (4.5904 + phi * 4.515439));
      return numerator / std::pow(1.0 - std::pow(phi / p, 3), kMaAhmadiExponent);
    }
    case G0Model::chialvo_sundaresan:
      return cs_value(phi) + kChialvoSundaresanCoefficient * phi * phi / std::pow(p - phi, 1.5);
    case G0Model::seed:
      return 1.0 / (1.0 - std::pow(phi / p, 4.0 * p / 3.0));
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double g0_derivative(const RadialDistribution& closure, double phi) {
  constexpr std::string_view kFunction = "g0_derivative";
  check_phi(closure, phi, kFunction);
  const double p = packing_parameter(closure, kFunction);
  switch (closure.model) {
    case G0Model::carnahan_starling:
      return cs_slope(phi);
    case G0Model::lun_savage:
      return 2.5 * std::pow(1.0 - phi / p, -2.5 * p - 1.0);
    case G0Model::torquato:
      if (phi <= kTorquatoFreezing) return cs_slope(phi);
      return cs_value(kTorquatoFreezing) * (p - kTorquatoFreezing) / ((p - phi) * (p - phi));
    case G0Model::ma_ahmadi: {
      const double numerator = 1.0 + phi * (2.5 + phi * (4.5904 + phi * 4.515439));
      const double numerator_slope = 2.5 + phi * (2.0 * 4.5904 + phi * 3.0 * 4.515439);
      const double base = 1.0 - std::pow(phi / p, 3);
      return numerator_slope / std::pow(base, kMaAhmadiExponent) +
             numerator * kMaAhmadiExponent * 3.0 * phi * phi / (p * p * p) *
                 std::pow(base, -kMaAhmadiExponent - 1.0);
    }
    case G0Model::chialvo_sundaresan: {
      const double gap = p - phi;
      return cs_slope(phi) + kChialvoSundaresanCoefficient * (2.0 * phi / std::pow(gap, 1.5) +
                                                              1.5 * phi * phi / std::pow(gap, 2.5));
    }
    case G0Model::seed: {
      if (!(phi > 0.0)) {
        detail::throw_invalid(kFunction, "the seed g_c has an infinite slope at phi = 0");
      }
      const double exponent = 4.0 * p / 3.0;
      const double x = std::pow(phi / p, exponent);
      return exponent * x / (phi * (1.0 - x) * (1.0 - x));
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace granular::theory
