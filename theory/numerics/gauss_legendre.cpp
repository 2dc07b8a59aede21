#include "theory/numerics/gauss_legendre.hpp"

#include <gsl/gsl_integration.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace granular::theory::numerics {

QuadratureRule gauss_legendre(int n, double a, double b) {
  if (n < 1) throw std::invalid_argument("gauss_legendre: n = " + std::to_string(n) + " < 1");
  struct TableDeleter {
    void operator()(gsl_integration_glfixed_table* t) const {
      gsl_integration_glfixed_table_free(t);
    }
  };
  const std::unique_ptr<gsl_integration_glfixed_table, TableDeleter> table(
      gsl_integration_glfixed_table_alloc(static_cast<std::size_t>(n)));
  if (!table) throw std::runtime_error("gsl_integration_glfixed_table_alloc failed");
  QuadratureRule rule;
  rule.nodes.resize(static_cast<std::size_t>(n));
  rule.weights.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (gsl_integration_glfixed_point(a, b, k, &rule.nodes[k], &rule.weights[k], table.get()) !=
        0) {
      throw std::runtime_error("gsl_integration_glfixed_point failed");
    }
  }
  return rule;
}

}  // namespace granular::theory::numerics
