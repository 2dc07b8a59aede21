#pragma once
/// @file erk_dormand_prince.hpp
/// Internal (theory/*.cpp only): ARKODE ERKStep (SUNDIALS 6.4) with the embedded Dormand-Prince
/// 5(4) table ARKODE_DORMAND_PRINCE_7_4_5 and optional root functions (event detection).
#include <exception>
#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace granular::theory::numerics {

class ErkDormandPrince {
 public:
  using Rhs = std::function<void(double t, std::span<const double> y, std::span<double> ydot)>;
  /// g_i(t, y); a root is a sign change of g_i in the configured direction.
  using RootFunctions =
      std::function<void(double t, std::span<const double> y, std::span<double> g)>;

  ErkDormandPrince(Rhs rhs, const std::vector<double>& y0, double t0, double relative_tolerance,
                   double absolute_tolerance, long max_steps);
  ~ErkDormandPrince();
  ErkDormandPrince(const ErkDormandPrince&) = delete;
  ErkDormandPrince& operator=(const ErkDormandPrince&) = delete;

  /// directions[i] = -1 (decreasing only), +1 (increasing only) or 0 (both).
  void set_roots(int count, RootFunctions functions, const std::vector<int>& directions);
  /// Upper bound on the step size (0 = none).
  void set_max_step(double h_max);

  struct Advance {
    double t = 0.0;           ///< time reached (t_out, or the root time)
    bool root_found = false;  ///< a root stopped the integration before t_out
    std::vector<int> roots;  ///< per root function: nonzero if it fired (sign = crossing direction)
  };
  /// Integrates towards t_out (ARK_NORMAL) and stops at the first root. Throws on solver failure.
  Advance advance(double t_out);
  [[nodiscard]] std::vector<double> state() const;
  [[nodiscard]] long steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace granular::theory::numerics
