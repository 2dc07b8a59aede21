// Stick-slip phases of a spring force (sim/core/observables/stick_slip.hpp) on synthetic signals
// with known phases: a sawtooth, the same with noise, a steady slide, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "sim/core/observables/stick_slip.hpp"

namespace granular::core::observables {
namespace {

/// A sawtooth sampled every dt = 0.01: the force rises at rate 1 for 90 samples (0.9 time
/// units), then falls back to 0 over 10 samples (the slip), `periods` times; plus Gaussian noise
/// of width sd.
void sawtooth(int periods, double sd, std::vector<double>& t, std::vector<double>& f) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, sd);
  for (int k = 0; k <= 100 * periods; ++k) {
    const int p = k % 100;
    const double v = p < 90 ? 0.01 * p : 0.9 - 0.09 * (p - 90);
    t.push_back(0.01 * k);
    f.push_back(v + (sd > 0.0 ? noise(rng) : 0.0));
  }
}

TEST(StickSlip, SawtoothGivesItsPhases) {
  // 10 periods of 0.9 stick and 0.1 slip, drops of 0.9.
  std::vector<double> t, f;
  sawtooth(10, 0.0, t, f);
  const StickSlipPhases p = stick_slip_phases(t, f, 1.0);
  ASSERT_EQ(p.slips, 10u);
  EXPECT_NEAR(p.mean_drop, 0.9, 1e-9);
  EXPECT_NEAR(p.max_drop, 0.9, 1e-9);
  EXPECT_NEAR(p.mean_slip_duration, 0.1, 1e-9);
  EXPECT_NEAR(p.mean_stick_duration, 0.9, 1e-9);
  EXPECT_NEAR(p.slip_rate, 1.0, 1e-9);
  EXPECT_NEAR(p.stick_fraction, 0.9, 1e-9);
  EXPECT_NEAR(p.slip_start[3], 3.9, 1e-9);
}

TEST(StickSlip, NoiseBelowTheThresholdAddsNoSlips) {
  // Noise of 0.2 K V0 dt per sample. During a stick an interval falls only when the noise
  // difference (sigma = 0.28 K V0 dt) beats the rise K V0 dt, a 3.5 sigma event (a few in 900
  // intervals), and such a fall drops far less than the 3 K V0 dt a slip needs. The ten real
  // slips (drops of 0.9, give or take the noise) are all found.
  std::vector<double> t, f;
  sawtooth(10, 0.2 * 0.01, t, f);
  const StickSlipPhases p = stick_slip_phases(t, f, 1.0);
  std::size_t big = 0;
  for (const double d : p.drop) big += d > 0.5;
  EXPECT_EQ(big, 10u);
  EXPECT_EQ(p.slips, 10u);
  EXPECT_NEAR(p.mean_drop, 0.9, 0.01);
}

TEST(StickSlip, SteadySlideHasNoStickOrSlip) {
  // A wall sliding with the motor: F fluctuates about a constant, with increments well below
  // K V0 dt.
  std::vector<double> t, f;
  for (int k = 0; k < 500; ++k) {
    t.push_back(0.01 * k);
    f.push_back(2.0 + 0.001 * std::sin(0.7 * k));
  }
  const StickSlipPhases p = stick_slip_phases(t, f, 1.0);
  EXPECT_EQ(p.slips, 0u);
  EXPECT_EQ(p.stick_fraction, 0.0);
}

TEST(StickSlip, RefusesBadInput) {
  const std::vector<double> t = {0.0, 1.0, 2.0}, f = {0.0, 1.0, 0.0};
  EXPECT_THROW((void)stick_slip_phases(t, {0.0, 1.0}, 1.0), std::invalid_argument);
  EXPECT_THROW((void)stick_slip_phases({0.0, 1.0}, {0.0, 1.0}, 1.0), std::invalid_argument);
  EXPECT_THROW((void)stick_slip_phases({0.0, 2.0, 1.0}, f, 1.0), std::invalid_argument);
  EXPECT_THROW((void)stick_slip_phases(t, f, 0.0), std::invalid_argument);
  EXPECT_NO_THROW((void)stick_slip_phases(t, f, 1.0));
}

}  // namespace
}  // namespace granular::core::observables
