#pragma once
/// @file gauss_legendre.hpp
/// Internal (theory/*.cpp only): Gauss-Legendre nodes and weights on [a, b] (GSL glfixed tables).
#include <vector>

namespace granular::theory::numerics {

struct QuadratureRule {
  std::vector<double> nodes;
  std::vector<double> weights;
};

/// n-point Gauss-Legendre rule on [a, b]; exact for polynomials of degree 2n - 1.
QuadratureRule gauss_legendre(int n, double a, double b);

}  // namespace granular::theory::numerics
