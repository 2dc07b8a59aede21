/// Tier: validation (quick; ~10 s). Real cases of the quick suite run end to end through
/// `granular validate`'s runner (compare/validation/runner.hpp) from the shipped case files in
/// data/validation: the scene runs with the analysis observers attached, the observable is
/// measured, the theory reference evaluated and the case file's own tolerance applied (the
/// tolerances and their reasons are in the case files). Seeds are fixed in the case files.
///  - q_const093_phi200_T, _Pxz: constant e = 0.93, phi = 0.2, N = 1372: T* and the shear stress
///    against the Gaussian-closure Enskog solution (rel 5% + 2 standard errors);
///  - q_smooth093_phi200_mft: the mean free time of the e(Vn) run against Enskog (rel 5% + 2 s.e.).
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "compare/validation/runner.hpp"

namespace granular::compare::validation {
namespace {

namespace fs = std::filesystem;

TEST(QuickValidationCase, ConstantRestitutionShearAgainstEnskogTheory) {
  const fs::path out = fs::temp_directory_path() / "granular_validation_quick_case_test";
  fs::remove_all(out);
  SuiteOptions o;
  o.case_dir = std::string(GRANULAR_SOURCE_DIR) + "/data/validation";
  o.out_dir = out.string();
  o.only = {"q_const093_phi200_T", "q_const093_phi200_Pxz", "q_smooth093_phi200_mft"};
  o.code_version = "test";
  o.progress_interval_s = 1e9;
  std::ostringstream log;
  const SuiteResult r = run_suite(o, log);
  ASSERT_EQ(r.cases.size(), 3u) << log.str();
  EXPECT_EQ(r.runs_executed, 2);  // the two _const093 cases share one run
  for (const auto& c : r.cases) {
    EXPECT_EQ(c.status, "PASS") << c.name << ": measured " << c.measured.value << " +- "
                                << c.measured.error << ", reference " << c.reference.value << " ("
                                << c.reference_note << ") " << c.note;
    EXPECT_TRUE(std::isfinite(c.measured.error) && c.measured.error > 0.0) << c.name;
    EXPECT_TRUE(fs::exists(out / "cases" / (c.name + ".json")));
    RecordProperty(c.name, std::to_string(c.measured.value) + " vs " + std::to_string(c.reference.value));
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace granular::compare::validation
