/// Tier: validation (quick; ~20 s). The summary's standard errors against the scatter of
/// independent runs. Sixteen seeds of the default scene (N = 1000, phi = 0.4, e(Vn) with
/// e0 = 0.93) each run 12 strain units of production after 20 of equilibration, sampled every
/// 0.05 strain. T* relaxes slowly (its integrated correlation time is ~1.7 strain units, from
/// a 1000-strain run at N = 2000), so one run holds ~7 independent samples of it: the blocking
/// analysis must say that the run is too short (converged = false), and its errors must still
/// be about the seed-to-seed scatter. A fixed 20-block error was 2.2 times too small here.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "compare/run_driver.hpp"
#include "sim/io/scene_file.hpp"

namespace granular::compare {
namespace {

TEST(ErrorBars, SummaryErrorsMatchTheSeedToSeedScatter) {
  constexpr int kSeeds = 16;
  std::vector<double> t, e;
  int flagged = 0;
  for (int s = 1; s <= kSeeds; ++s) {
    const core::Scene scene = io::load_scene(
        std::string(GRANULAR_SOURCE_DIR) + "/data/scenes/default.toml",
        {{"particles.count", "1000"},
         {"run.duration_strain", "12"},
         {"output.sample_interval_strain", "0.05"},
         {"output.snapshot_interval_strain", "0"},
         {"seed", std::to_string(1000 + s)}});
    RunOptions o;
    o.quiet = true;
    const nlohmann::json j = nlohmann::json::parse(run_scene(scene, o).summary_json);
    t.push_back(j.at("T_star").get<double>());
    e.push_back(j.at("T_star_err").get<double>());
    if (!j.at("error_analysis").at("quantities").at("T_star").at("converged").get<bool>())
      ++flagged;
  }
  double mean = 0.0;
  for (double v : t) mean += v;
  mean /= kSeeds;
  double s2 = 0.0, e2 = 0.0;
  for (int k = 0; k < kSeeds; ++k) {
    s2 += (t[k] - mean) * (t[k] - mean);
    e2 += e[k] * e[k];
  }
  const double scatter = std::sqrt(s2 / (kSeeds - 1));
  const double rms_error = std::sqrt(e2 / kSeeds);
  // The s.d. over 16 seeds has a relative uncertainty of 1/sqrt(30) = 18 %, and each error
  // estimate from ~8 blocks one of ~25 % (16 of them average to ~7 %): the band 0.6 ... 1.7
  // is about 2.5 standard deviations wide on either side (log scale).
  EXPECT_GT(scatter / rms_error, 0.6) << "scatter " << scatter << ", rms error " << rms_error;
  EXPECT_LT(scatter / rms_error, 1.7) << "scatter " << scatter << ", rms error " << rms_error;
  // With ~7 independent samples no run should reach 32 independent blocks; allow a few.
  EXPECT_GE(flagged, kSeeds - 3);
  RecordProperty("scatter_over_error", std::to_string(scatter / rms_error));
}

}  // namespace
}  // namespace granular::compare
