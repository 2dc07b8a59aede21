#include "compare/validation/runner.hpp"


#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

#include "compare/distributed/process_group.hpp"
#include "compare/distributed/task_farm.hpp"
#include "compare/json_file.hpp"
#include "compare/progress.hpp"
#include "compare/run_driver.hpp"
#include "compare/validation/references.hpp"
#include "compare/validation/run_analysis.hpp"
#include "compare/validation/json_number.hpp"
#include "sim/core/interrupt.hpp"

namespace granular::compare::validation {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Progress lines of one run (every `interval` wall seconds, on samples).
class ProgressObserver final : public core::Observer {
 public:
  ProgressObserver(std::string label, double t_end, double interval, std::ostream& log,
                   std::mutex& mutex)
      : label_(std::move(label)), t_end_(t_end), interval_(interval), log_(log), mutex_(mutex) {}
  void on_sample(const core::Sample& s) override {
    if (seconds_since(last_) < interval_) return;
    last_ = Clock::now();
    const double wall = seconds_since(start_);
    const double frac = t_end_ > 0.0 ? s.state.time / t_end_ : 0.0;
    const double eta = frac > 0.0 ? wall * (1.0 - frac) / frac : kNaN;
    std::lock_guard<std::mutex> lock(mutex_);
    char buf[256];
    std::snprintf(buf, sizeof buf, "[validate]   %s: t* %.1f/%.1f (%4.1f%%) %s, %.3g collisions, ETA %s\n",
                  label_.c_str(), s.state.time, t_end_, 100.0 * frac,
                  s.production ? "production" : "equilibration", static_cast<double>(s.collisions),
                  hms(eta).c_str());
    log_ << buf << std::flush;
  }

 private:
  std::string label_;
  double t_end_;
  double interval_;
  std::ostream& log_;
  std::mutex& mutex_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_ = Clock::now();
};

std::string short_scene(const core::Scene& s) {
  std::ostringstream o;
  o << "N=" << s.particles.count << " phi=" << s.particles.solid_fraction;
  if (s.engine == core::EngineKind::kDem) {
    // The DEM's own contact laws (the collision keys describe hard spheres).
    o << " dem " << s.dem.normal_model;
    if (s.dem.normal_model == "hertz" && s.dem.hertz_damping == "restitution")
      o << " e=" << s.dem.restitution;
    o << " " << s.dem.tangential_model;
    if (s.dem.mu > 0.0) o << " mu=" << s.dem.mu;
  } else {
    if (const auto* c = std::get_if<core::ConstantRestitution>(&s.restitution))
      o << " e=" << c->e;
    else
      o << " e0=" << std::get<core::ImpactVelocityRestitution>(s.restitution).e0 << "(V)";
    if (const auto* r = std::get_if<core::RoughWalton>(&s.tangential))
      o << " mu=" << r->mu << " beta0=" << r->beta0;
  }
  const core::UnitSystem u = core::reduced_units(s);
  o << " t*=" << s.run.equilibration / u.time << "+" << s.run.duration / u.time;
  return o.str();
}

std::string case_key(const ValidationCase& c, const std::string& own_run,
                     const std::vector<std::string>& dep_runs, const std::string& code_version) {
  std::string text = c.file_text + "\nrun " + own_run;
  for (const auto& d : dep_runs) text += "\ndep " + d;
  text += "\ncode " + code_version;
  return fnv1a_hex(text);
}

json case_result_json(const ValidationCase& c, const CaseResult& r, const std::string& key,
                      const json& record) {
  json j = {{"name", r.name},
            {"key", key},
            {"status", r.status},
            {"observable", r.observable},
            {"figure", r.figure},
            {"suite", r.suite},
            {"description", c.description},
            {"measured", {{"value", num(r.measured.value)}, {"error", num(r.measured.error)}}},
            {"reference",
             {{"value", num(r.reference.value)},
              {"error", num(r.reference.error)},
              {"text", r.reference_text},
              {"note", r.reference_note}}},
            {"tolerance",
             {{"kind", tolerance_kind_name(c.tolerance.kind)},
              {"value", c.tolerance.value},
              {"sigma", c.tolerance.sigma},
              {"text", r.tolerance_text},
              {"reason", r.tolerance_reason}}},
            {"verdict",
             {{"deviation", num(r.verdict.deviation)},
              {"relative", num(r.verdict.relative)},
              {"allowed", num(r.verdict.allowed)},
              {"combined_error", num(r.verdict.combined_error)}}},
            {"note", r.note},
            {"run", r.run},
            {"run_wall_s", r.run_wall_s}};
  if (r.reference.low) j["reference"]["low"] = *r.reference.low;
  if (r.reference.high) j["reference"]["high"] = *r.reference.high;
  if (const auto* p = std::get_if<PublishedReference>(&c.reference)) j["reference"]["source"] = p->source;
  j["reference"]["type"] = std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, TheoryReference>) return "theory";
        if constexpr (std::is_same_v<T, PublishedReference>) return "published";
        if constexpr (std::is_same_v<T, CaseReference>) return "case";
        return "measured";
      },
      c.reference);
  if (const auto* t = std::get_if<TheoryReference>(&c.reference)) {
    j["reference"]["function"] = t->function;
    j["reference"]["args"] = t->args;
  }
  if (const auto* cr = std::get_if<CaseReference>(&c.reference)) j["reference"]["case"] = cr->case_name;
  if (record.contains("scene_info")) j["scene_info"] = record["scene_info"];
  return j;
}

CaseResult case_result_from_json(const json& j) {
  CaseResult r;
  r.name = j.value("name", "");
  r.status = j.value("status", "ERROR");
  r.observable = j.value("observable", "");
  r.figure = j.value("figure", "");
  r.suite = j.value("suite", "");
  r.measured = {get_num(j["measured"]["value"]), get_num(j["measured"]["error"])};
  r.reference.value = get_num(j["reference"]["value"]);
  r.reference.error = get_num(j["reference"]["error"]);
  if (j["reference"].contains("low")) r.reference.low = j["reference"]["low"].get<double>();
  if (j["reference"].contains("high")) r.reference.high = j["reference"]["high"].get<double>();
  r.reference_text = j["reference"].value("text", "");
  r.reference_note = j["reference"].value("note", "");
  r.tolerance_text = j["tolerance"].value("text", "");
  r.tolerance_reason = j["tolerance"].value("reason", "");
  r.verdict.pass = r.status == "PASS";
  r.verdict.deviation = get_num(j["verdict"]["deviation"]);
  r.verdict.relative = get_num(j["verdict"]["relative"]);
  r.verdict.allowed = get_num(j["verdict"]["allowed"]);
  r.note = j.value("note", "");
  r.run = j.value("run", "");
  r.run_wall_s = j.value("run_wall_s", 0.0);
  return r;
}

struct RunJob {
  std::string key;
  const core::Scene* scene = nullptr;
  std::vector<std::string> case_names;
  std::string from_key;     ///< non-empty: starts from that run's final checkpoint
  bool keep_state = false;  ///< another run starts from this one: keep runs/<key>/checkpoint.h5
};

/// What the log calls a run: its first case, and how many more share it.
std::string label_of(const RunJob& job) {
  return job.case_names.front() +
         (job.case_names.size() > 1 ? " (+" + std::to_string(job.case_names.size() - 1) + ")" : "");
}

/// Where a kept run leaves its files (summary, trajectory, final checkpoint).
fs::path kept_run_dir(const fs::path& out, const std::string& key) { return out / "runs" / key; }

}  // namespace

std::string fnv1a_hex(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string run_key(const ValidationCase& c, const std::string& code_version) {
  return fnv1a_hex(c.scene.resolved.source_text + "\nanalysis " + std::to_string(kAnalysisVersion) +
                   "\ncode " + code_version);
}

bool SuiteResult::all_pass() const {
  return !interrupted &&
         std::all_of(cases.begin(), cases.end(), [](const CaseResult& c) {
           return c.status == "PASS" || c.status == "KNOWN" || c.status == "XPASS";
         });
}

std::vector<const ValidationCase*> select_cases(const std::vector<ValidationCase>& all,
                                                const std::string& suite,
                                                const std::vector<std::string>& only) {
  std::map<std::string, const ValidationCase*> by_name;
  for (const auto& c : all) by_name[c.name] = &c;
  std::set<std::string> chosen;
  std::vector<std::string> queue;
  if (!only.empty()) {
    for (const auto& n : only) {
      if (!by_name.count(n)) throw std::invalid_argument("no validation case named '" + n + "'");
      queue.push_back(n);
    }
  } else {
    for (const auto& c : all)
      if (suite == "all" || c.suite == suite) queue.push_back(c.name);
  }
  while (!queue.empty()) {
    const std::string n = queue.back();
    queue.pop_back();
    if (!chosen.insert(n).second) continue;
    if (const auto* cr = std::get_if<CaseReference>(&by_name.at(n)->reference)) {
      if (!by_name.count(cr->case_name))
        throw CaseFileError(by_name.at(n)->path + ": reference case '" + cr->case_name +
                            "' does not exist");
      queue.push_back(cr->case_name);
    }
    if (const std::string& from = by_name.at(n)->start_from; !from.empty()) {
      if (!by_name.count(from))
        throw CaseFileError(by_name.at(n)->path + ": start_from case '" + from + "' does not exist");
      queue.push_back(from);
    }
  }
  std::vector<const ValidationCase*> out;
  for (const auto& c : all)
    if (chosen.count(c.name)) out.push_back(&c);
  return out;
}

Measured measured_value(const json& record, const std::string& observable,
                        const ValidationCase* for_case, std::string* note) {
  if (observable == "free_time_alpha") {
    std::vector<double> w = {1.0, 10.0};
    if (for_case && for_case->measure_options.count("tau_window"))
      w = for_case->measure_options.at("tau_window");
    const AlphaFit f = free_time_alpha(record, w[0], w[1]);
    if (note) {
      std::ostringstream o;
      o << "binned ML power law over tau* in [" << f.tau_lo << ", " << f.tau_hi << "] (" << w[0]
        << "-" << w[1] << " mean free times), " << f.samples << " free times";
      *note = o.str();
    }
    return {f.alpha, f.error};
  }
  const json& m = record.at("measurements");
  if (!m.contains(observable)) {
    if (note) *note = "observable not in the run record";
    return {kNaN, kNaN};
  }
  if (note) *note = m[observable].value("note", "");
  return {get_num(m[observable]["value"]), get_num(m[observable]["error"])};
}

CaseResult evaluate_case(const ValidationCase& c, const json& record, const CaseLookup& lookup) {
  CaseResult r;
  r.name = c.name;
  r.observable = c.observable;
  r.figure = c.figure;
  r.suite = c.suite;
  r.reference_text = describe(c.reference);
  r.tolerance_text = describe(c.tolerance);
  r.tolerance_reason = c.tolerance.reason;
  r.run_wall_s = record.contains("summary") ? record["summary"].value("wall_time_s", 0.0) : 0.0;
  r.status = "ERROR";
  r.measured = {kNaN, kNaN};
  r.reference.value = kNaN;
  try {
    if (record.contains("error")) throw std::runtime_error("run failed: " + record["error"].get<std::string>());
    r.measured = measured_value(record, c.observable, &c, &r.note);
    const MeasuredLookup same_run = [&](const std::string& name) -> std::optional<Measured> {
      const Measured m = measured_value(record, name, &c, nullptr);
      if (!std::isfinite(m.value)) return std::nullopt;
      return m;
    };
    std::visit(
        [&](const auto& ref) {
          using T = std::decay_t<decltype(ref)>;
          if constexpr (std::is_same_v<T, TheoryReference>) {
            const TheoryEvaluation ev = evaluate_theory(ref, c.scene.resolved, same_run);
            r.reference = ev.value;
            r.reference_note = ev.note;
          } else if constexpr (std::is_same_v<T, PublishedReference>) {
            if (ref.value) r.reference.value = *ref.value;
            r.reference.error = ref.error;
            r.reference.low = ref.low;
            r.reference.high = ref.high;
            r.reference_note = ref.source;
          } else if constexpr (std::is_same_v<T, CaseReference>) {
            const CaseLookupResult other = lookup ? lookup(ref.case_name) : CaseLookupResult{};
            if (!other.case_file || !other.record)
              throw std::runtime_error("referenced case '" + ref.case_name + "' has no result");
            if (other.record->contains("error"))
              throw std::runtime_error("referenced case '" + ref.case_name + "' failed to run");
            const std::string obs = ref.observable.empty() ? other.case_file->observable : ref.observable;
            const Measured m = measured_value(*other.record, obs, other.case_file, nullptr);
            r.reference.value = m.value;
            r.reference.error = std::isfinite(m.error) ? m.error : 0.0;
            r.reference_note = "measured " + obs + " of case " + ref.case_name;
          } else {
            const Measured m = measured_value(record, ref.observable, &c, nullptr);
            r.reference.value = ref.factor * m.value;
            r.reference.error = std::isfinite(m.error) ? ref.factor * m.error : 0.0;
            r.reference_note = "measured " + ref.observable + " of the same run";
          }
        },
        c.reference);
    if (!std::isfinite(r.measured.value)) {
      r.status = "FAIL";
      if (r.note.empty()) r.note = "not measured";
      r.verdict.text = r.tolerance_text;
      return r;
    }
    r.verdict = apply_tolerance(c.tolerance, r.measured, r.reference);
    r.status = r.verdict.pass ? "PASS" : "FAIL";
    if (!c.known_disagreement.empty()) {
      r.status = r.verdict.pass ? "XPASS" : "KNOWN";
      r.note = (r.note.empty() ? "" : r.note + "; ") + "known disagreement: " + c.known_disagreement;
    }
  } catch (const std::exception& e) {
    r.status = "ERROR";
    r.note = e.what();
  }
  return r;
}

SuiteResult run_suite(const SuiteOptions& opt, std::ostream& log) {
  const auto t0 = Clock::now();
  const std::vector<ValidationCase> all = load_cases(opt.case_dir);
  const std::vector<const ValidationCase*> selected = select_cases(all, opt.suite, opt.only);
  const fs::path out(opt.out_dir);
  fs::create_directories(out / "runs");
  fs::create_directories(out / "cases");

  std::map<std::string, std::string> key_of;  // case name -> run key
  std::map<std::string, const ValidationCase*> by_name;
  for (const auto* c : selected) by_name[c->name] = c;
  // A run that starts from another's state depends on that run's key too (chains resolve
  // recursively; select_cases brought every source in).
  std::function<std::string(const ValidationCase&, int)> key_for = [&](const ValidationCase& c,
                                                                      int depth) -> std::string {
    if (auto it = key_of.find(c.name); it != key_of.end()) return it->second;
    if (depth > 32) throw CaseFileError(c.path + ": start_from chain loops");
    std::string k = run_key(c, opt.code_version);
    if (!c.start_from.empty())
      k = fnv1a_hex(k + "\nfrom " + key_for(*by_name.at(c.start_from), depth + 1));
    return key_of[c.name] = k;
  };
  for (const auto* c : selected) (void)key_for(*c, 0);
  auto dep_keys = [&](const ValidationCase& c) {
    std::vector<std::string> d;
    if (const auto* cr = std::get_if<CaseReference>(&c.reference)) d.push_back(key_of.at(cr->case_name));
    return d;
  };

  // Which cases are already done?
  std::map<std::string, CaseResult> done;
  std::map<std::string, std::string> ckey;
  for (const auto* c : selected) {
    ckey[c->name] = case_key(*c, key_of[c->name], dep_keys(*c), opt.code_version);
    if (opt.force) continue;
    if (auto j = read_json_record(out / "cases" / (c->name + ".json"));
        j && j->value("key", "") == ckey[c->name] && j->value("status", "") != "ERROR") {
      CaseResult r = case_result_from_json(*j);
      r.cached = true;
      done[c->name] = r;
    }
  }

  // Runs needed: those of unfinished cases and of the cases they reference.
  std::map<std::string, RunJob> jobs_by_key;
  std::vector<std::string> job_order;
  for (const auto* c : selected) {
    if (done.count(c->name)) continue;
    std::vector<const ValidationCase*> need = {c};
    if (const auto* cr = std::get_if<CaseReference>(&c->reference)) need.push_back(by_name.at(cr->case_name));
    for (std::size_t q = 0; q < need.size(); ++q) {
      const ValidationCase* n = need[q];
      const std::string& k = key_of[n->name];
      auto [it, inserted] = jobs_by_key.try_emplace(k);
      if (inserted) {
        it->second.key = k;
        it->second.scene = &n->scene.resolved;
        job_order.push_back(k);
      }
      if (!n->start_from.empty()) {
        it->second.from_key = key_of[n->start_from];
        need.push_back(by_name.at(n->start_from));
      }
      if (std::find(it->second.case_names.begin(), it->second.case_names.end(), n->name) ==
          it->second.case_names.end())
        it->second.case_names.push_back(n->name);
    }
  }
  for (const auto& k : job_order)
    if (const std::string& f = jobs_by_key[k].from_key; !f.empty()) jobs_by_key.at(f).keep_state = true;
  std::map<std::string, json> records;
  std::vector<RunJob*> to_run;
  for (const auto& k : job_order) {
    const bool state_there = fs::exists(kept_run_dir(out, k) / "checkpoint.h5");
    if (!opt.force && (!jobs_by_key[k].keep_state || state_there)) {
      if (auto j = read_json_record(out / "runs" / (k + ".json")); j && !j->contains("error")) {
        records[k] = std::move(*j);
        continue;
      }
    }
    to_run.push_back(&jobs_by_key[k]);
  }
  SuiteResult result;
  {
    std::set<std::string> keys;
    for (const auto* c : selected) keys.insert(key_of[c->name]);
    result.runs_total = static_cast<int>(keys.size());
  }
  const distributed::ProcessGroup& group = distributed::process_group();
  if (group.root())
    log << "[validate] " << selected.size() << " cases (" << done.size() << " cached), "
        << result.runs_total << " runs (" << to_run.size() << " to simulate, " << opt.jobs
        << " job" << (opt.jobs == 1 ? "" : "s")
        << (group.size > 1 ? " on each of " + std::to_string(group.size) + " ranks" : "")
        << "), output " << opt.out_dir << "\n"
        << std::flush;

  // ---- simulate: one farm task per run, the longest first (estimate_run_cost); a run that
  // starts from another run's state waits until that run has succeeded ----
  std::vector<distributed::FarmTask> tasks;
  std::map<std::string, int> task_of;
  for (const RunJob* job : to_run) {
    task_of[job->key] = static_cast<int>(tasks.size());
    tasks.push_back({job->key, label_of(*job), estimate_run_cost(*job->scene), -1});
  }
  for (std::size_t i = 0; i < to_run.size(); ++i)
    if (auto it = task_of.find(to_run[i]->from_key); it != task_of.end()) tasks[i].after = it->second;
  std::mutex mutex;  // the log
  std::atomic<int> started{0};
  const distributed::Execute execute = [&](std::size_t i, const distributed::Placement& where)
      -> std::optional<std::string> {
    const RunJob& job = *to_run[i];
    const std::string label = tasks[i].label;
    std::string names;
    for (const auto& n : job.case_names) names += (names.empty() ? "" : ", ") + n;
    {
      std::lock_guard<std::mutex> lock(mutex);
      log << "[validate] start run ";
      if (where.size > 1) log << "on rank " << where.rank << " (" << where.host << ") ";
      else log << ++started << "/" << to_run.size() << " ";
      log << job.key << " [" << short_scene(*job.scene) << "] for " << names << "\n" << std::flush;
    }
    // A run that throws fails its task (and the runs that start from it); on_outcome records
    // the message, and the run is not cached.
    json rec;
    try {
      core::Scene scene = *job.scene;
      if (!job.from_key.empty())
        scene.initial.from = (kept_run_dir(out, job.from_key) / "checkpoint.h5").string();
      RunAnalysis analysis(scene);
      const core::UnitSystem u = core::reduced_units(scene);
      ProgressObserver progress(label, (scene.run.equilibration + scene.run.duration) / u.time,
                                opt.progress_interval_s, log, mutex);
      RunOptions ro;
      ro.quiet = true;
      ro.code_version = opt.code_version;
      ro.observers = analysis.observers();
      ro.observers.push_back(&progress);
      if (job.keep_state) {  // its final state starts another run
        ro.out_dir = kept_run_dir(out, job.key).string();
        ro.force = true;
      }
      const RunResult rr = run_scene(scene, ro);
      if (rr.interrupted) return std::nullopt;
      rec = analysis.record(rr.summary_json);
    } catch (const core::Interrupted&) {
      return std::nullopt;  // stopped while building the initial state
    }
    if (where.size > 1) rec["rank"] = {{"rank", where.rank}, {"ranks", where.size}, {"host", where.host}};
    return rec.dump();
  };
  int finished = 0;
  bool stopped = false;
  const distributed::OnOutcome on_outcome = [&](std::size_t i, const distributed::TaskOutcome& o) {
    const RunJob& job = *to_run[i];
    std::lock_guard<std::mutex> lock(mutex);
    switch (o.status) {
      case distributed::TaskStatus::kNotRun:
        return;
      case distributed::TaskStatus::kInterrupted:
        stopped = true;
        log << "[validate] interrupted during " << tasks[i].label << " (not saved)\n" << std::flush;
        return;
      case distributed::TaskStatus::kLost:
      case distributed::TaskStatus::kFailed:
        // Not cached: the next invocation runs it again.
        records[job.key] = {{"error", o.text}};
        log << "[validate] run " << tasks[i].label << " " << distributed::status_name(o.status) << ": " << o.text
            << "\n" << std::flush;
        return;
      case distributed::TaskStatus::kDone:
        break;
    }
    json rec = json::parse(o.text);
    rec["run_key"] = job.key;
    rec["cases"] = job.case_names;
    rec["code_version"] = opt.code_version;
    rec["wall_s"] = o.wall_s;
    try {
      write_json_record(out / "runs" / (job.key + ".json"), rec);
    } catch (const std::exception& e) {
      log << "[validate] warning: " << e.what() << "\n";
    }
    records[job.key] = std::move(rec);
    const json& rr = records[job.key];
    log << "[validate] done  run " << ++finished << "/" << to_run.size() << " " << tasks[i].label << " in "
        << hms(o.wall_s);
    if (rr.contains("summary"))
      log << ", " << rr["summary"].value("collisions", 0LL) << " collisions, T* = "
          << get_num(rr["measurements"]["T_star"]["value"]);
    log << " (suite elapsed " << hms(seconds_since(t0)) << ")\n" << std::flush;
  };
  distributed::FarmOptions fo;
  fo.threads = std::max(1, opt.jobs);
  fo.rank_timeout_s = opt.rank_timeout_s;
  fo.claim_dir = (out / "runs").string();
  fo.say = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex);
    log << "[validate] " << line << "\n" << std::flush;
  };
  (void)distributed::run_farm(tasks, execute, on_outcome, fo);
  if (!group.root()) {
    result.worker = true;
    return result;
  }
  result.runs_executed = finished;
  result.interrupted = stopped;

  // ---- evaluate ----
  const CaseLookup lookup = [&](const std::string& name) -> CaseLookupResult {
    auto c = by_name.find(name);
    if (c == by_name.end()) return {};
    auto rec = records.find(key_of[name]);
    if (rec == records.end()) {
      if (auto j = read_json_record(out / "runs" / (key_of[name] + ".json"))) rec = records.emplace(key_of[name], *j).first;
      else return {c->second, nullptr};
    }
    return {c->second, &rec->second};
  };
  for (const auto* c : selected) {
    if (done.count(c->name)) {
      result.cases.push_back(done[c->name]);
      continue;
    }
    const CaseLookupResult own = lookup(c->name);
    if (!own.record) {
      CaseResult r;
      r.name = c->name;
      r.observable = c->observable;
      r.figure = c->figure;
      r.suite = c->suite;
      r.status = "ERROR";
      r.note = result.interrupted ? "not run (interrupted)" : "no run record";
      r.measured = {kNaN, kNaN};
      r.reference.value = kNaN;
      r.reference_text = describe(c->reference);
      r.tolerance_text = describe(c->tolerance);
      result.cases.push_back(r);
      continue;
    }
    CaseResult r = evaluate_case(*c, *own.record, lookup);
    r.run = key_of[c->name];
    write_json_record(out / "cases" / (c->name + ".json"), case_result_json(*c, r, ckey[c->name], *own.record));
    result.cases.push_back(r);
  }
  result.wall_s = seconds_since(t0);
  return result;
}

std::string format_table(const SuiteResult& r, bool md) {
  auto f = [](double x, int prec = 4) {
    if (!std::isfinite(x)) return std::string("n/a");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*g", prec, x);
    return std::string(buf);
  };
  std::ostringstream o;
  if (md) {
    o << "| case | observable | measured ± error | reference | deviation | tolerance | result |\n"
      << "|---|---|---|---|---|---|---|\n";
  } else {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%-34s %-19s %-22s %-26s %-9s %-16s %s\n", "case", "observable",
                  "measured +- error", "reference", "dev", "tolerance", "result");
    o << buf << std::string(140, '-') << "\n";
  }
  for (const auto& c : r.cases) {
    std::string ref;
    if (c.reference.low && c.reference.high)
      ref = "[" + f(*c.reference.low) + ", " + f(*c.reference.high) + "]";
    else
      ref = f(c.reference.value) + (c.reference.error > 0 ? " +- " + f(c.reference.error, 2) : "");
    const std::string meas = f(c.measured.value) + " +- " + f(c.measured.error, 2);
    std::string dev = std::isfinite(c.verdict.relative)
                          ? (c.verdict.relative >= 0 ? "+" : "") + f(100.0 * c.verdict.relative, 3) + "%"
                          : (c.reference.low ? f(c.verdict.deviation, 3) : "n/a");
    if (!std::isfinite(c.measured.value)) dev = "n/a";
    if (c.status == "ERROR") dev = "-";
    const std::string status = c.status + (c.cached ? " (cached)" : "");
    if (md) {
      o << "| " << c.name << " | " << c.observable << " | " << meas << " | " << ref << " | " << dev
        << " | " << c.tolerance_text << " | " << (c.status == "PASS" ? "PASS" : "**" + c.status + "**")
        << " |\n";
    } else {
      char buf[512];
      std::snprintf(buf, sizeof buf, "%-34s %-19s %-22s %-26s %-9s %-16s %s\n", c.name.c_str(),
                    c.observable.c_str(), meas.c_str(), ref.c_str(), dev.c_str(),
                    c.tolerance_text.c_str(), status.c_str());
      o << buf;
      if (c.status == "ERROR") o << "    error: " << c.note << "\n";
    }
  }
  return o.str();
}

}  // namespace granular::compare::validation
