#pragma once
/// @file radial_distribution.hpp
/// Pair distribution at contact g0(phi) for monodisperse hard spheres: the closures used by the
/// kinetic theories of this module, selectable by name. Every closure has a stated validity range
/// [0, phi_limit) and throws std::invalid_argument outside it (THEORY.md §1.1).
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace granular::theory {

enum class G0Model {
  carnahan_starling,   ///< Carnahan & Starling (1969) contact value of the CS equation of state
  lun_savage,          ///< Lun & Savage (1986)
  torquato,            ///< Torquato (1995): CS below freezing, pole at random close packing above
  ma_ahmadi,           ///< Ma & Ahmadi (1986)
  chialvo_sundaresan,  ///< Chialvo & Sundaresan (2013), their Eq. 31
  seed,                ///< the paper's g_c (Zamankhan et al. 2002, text after Eq. 15)
};

/// A g0 closure and its packing parameter. `packing_limit` is the model's maximum solid fraction
/// parameter (phi_max for Lun-Savage, phi_c for Torquato and Chialvo-Sundaresan, phi_m for
/// Ma-Ahmadi and the seed g_c); NaN selects the model's default (see g0_default_packing_limit).
/// Carnahan-Starling has no such parameter (it must stay NaN).
struct RadialDistribution {
  G0Model model = G0Model::carnahan_starling;
  double packing_limit = std::numeric_limits<double>::quiet_NaN();
};

/// Parses a model name (case-insensitive, '-' or '_'): carnahan-starling | cs, lun-savage | ls,
/// torquato, ma-ahmadi, chialvo-sundaresan, seed | gc. Throws std::invalid_argument listing the
/// valid names otherwise.
G0Model parse_g0_model(std::string_view name);

/// Canonical name ("carnahan-starling", ...).
std::string g0_model_name(G0Model model);

/// All canonical names, for help texts.
std::vector<std::string> g0_model_names();

/// Default packing parameter: Lun-Savage 0.64, Torquato 0.64, Ma-Ahmadi 0.64356,
/// Chialvo-Sundaresan 0.64, seed 0.65 (THEORY.md §1.1 assumption: the OCR does not show phi_m);
/// NaN for Carnahan-Starling.
double g0_default_packing_limit(G0Model model);

/// Upper end (exclusive) of the validity range of the closure: the packing parameter (the pole of
/// g0) for the five divergent closures, and 0.6 for Carnahan-Starling (the CS fluid branch is
/// accurate to ~1% below freezing, phi = 0.494, tolerable in the metastable branch up to ~0.58,
/// and physically meaningless near random close packing where it stays finite).
double g0_phi_limit(const RadialDistribution& closure);

/// Contact value g0(phi), dimensionless, for 0 <= phi < g0_phi_limit(closure).
///  - CS:      g0 = (1 - phi/2)/(1 - phi)^3                                  [Carnahan-Starling]
///  - LS:      g0 = (1 - phi/phi_max)^(-2.5 phi_max)                          [Lun & Savage 1986]
///  - Torquato: CS for phi <= 0.49; g0_CS(0.49)(phi_c - 0.49)/(phi_c - phi) above [Torquato 1995]
///  - MA:      g0 = (1 + 2.5phi + 4.5904phi^2 + 4.515439phi^3)/[1 - (phi/phi_m)^3]^0.67802
///             [Ma & Ahmadi 1986; 4.5904 = B4/4 of the virial series — MFIX's 4.5094 is a typo]
///  - CS13:    g0 = g0_CS + 0.58 phi^2/(phi_c - phi)^(3/2)            [Chialvo & Sundaresan 2013]
///  - seed:    g_c = [1 - (phi/phi_m)^(4 phi_m/3)]^(-1)             [Zamankhan et al. 2002, Eq. 15]
///             (not analytic at phi = 0: g_c - 1 ~ (phi/phi_m)^0.87, no exact low-density limit)
/// Throws std::invalid_argument for phi outside the range or an invalid packing parameter.
double g0(const RadialDistribution& closure, double phi);

/// dg0/dphi (same range; for the seed g_c phi must be > 0, where the derivative is finite).
double g0_derivative(const RadialDistribution& closure, double phi);

}  // namespace granular::theory
