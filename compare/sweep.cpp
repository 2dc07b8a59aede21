#include "compare/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "compare/distributed/process_group.hpp"
#include "compare/distributed/task_farm.hpp"
#include "compare/json_file.hpp"
#include "compare/progress.hpp"
#include "compare/run_driver.hpp"
#include "compare/validation/runner.hpp"
#include "sim/core/interrupt.hpp"
#include "sim/io/atomic_file.hpp"
#include "sim/io/checkpoint.hpp"

namespace granular::compare {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// Splits at commas outside [...] and quotes.
std::vector<std::string> split_values(const std::string& s) {
  std::vector<std::string> out(1);
  int depth = 0;
  char quote = 0;
  for (const char c : s) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[') {
      ++depth;
    } else if (c == ']') {
      --depth;
    } else if (c == ',' && depth == 0) {
      out.emplace_back();
      continue;
    }
    out.back() += c;
  }
  return out;
}

/// "start:stop:count" as count evenly spaced numbers, if `s` has that form.
std::optional<std::vector<std::string>> linear_range(const std::string& s) {
  double a = 0, b = 0;
  int n = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%lf:%lf:%d%c", &a, &b, &n, &tail) != 3) return std::nullopt;
  if (n < 2) throw std::invalid_argument("--vary '" + s + "': a range start:stop:count needs count >= 2");
  std::vector<std::string> v;
  for (int i = 0; i < n; ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.12g", a + (b - a) * i / (n - 1));
    v.emplace_back(buf);
  }
  return v;
}

/// The part of a point's name for one value: the key's last component, '=', the value with
/// characters unsafe in file names replaced.
std::string name_part(const std::string& key, const std::string& value) {
  std::string k = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  std::string v;
  for (const char c : value) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+') v += c;
    else if (c != '"' && c != '\'') v += '_';
  }
  return k + "=" + v;
}

json plan_json(const SweepOptions& opt, const std::vector<SweepPoint>& points) {
  json axes = json::array();
  for (const auto& a : opt.axes) axes.push_back({{"key", a.key}, {"values", a.values}});
  json sets = json::array();
  for (const auto& [k, v] : opt.sets) sets.push_back(k + "=" + v);
  json pts = json::array();
  for (const auto& p : points) pts.push_back({{"name", p.name}, {"scene", p.scene.source_text}});
  return {{"scene_path", opt.scene_path}, {"sets", sets}, {"axes", axes}, {"points", pts}};
}

/// Refuses a DIR that holds something other than this sweep, unless --force.
void check_out_dir(const SweepOptions& opt, const json& plan) {
  const fs::path out(opt.out_dir);
  std::error_code ec;
  if (!fs::exists(out, ec) || fs::is_empty(out, ec) || opt.force) return;
  const std::optional<json> old = read_json_record(out / "plan.json");
  if (!old)
    throw std::runtime_error("--out " + opt.out_dir +
                             " is not empty and holds no sweep (plan.json): choose another directory, "
                             "or --force to run into it");
  if ((*old)["points"] != plan["points"])
    throw std::runtime_error("--out " + opt.out_dir +
                             " holds a sweep of other points (another scene, --set or --vary; see its "
                             "plan.json): choose another directory, or --force to replace its results");
}

/// Scalar numbers of a summary, in its order.
std::vector<std::pair<std::string, double>> scalars(const json& summary) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [k, v] : summary.items())
    if (v.is_number() || v.is_boolean()) out.emplace_back(k, v.is_boolean() ? (v.get<bool>() ? 1.0 : 0.0) : v.get<double>());
  return out;
}

std::string csv_value(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

/// Why the checkpoint a stopped run left cannot continue it ("" if it can): it must exist,
/// belong to this point's scene and this code version, and end before the run does.
std::string resumable(const fs::path& checkpoint, const core::Scene& scene, const SweepOptions& opt) {
  std::error_code ec;
  if (opt.force || !fs::exists(checkpoint, ec)) return "no checkpoint";
  try {
    const io::CheckpointData ck = io::read_checkpoint(checkpoint.string());
    if (ck.code_version != opt.code_version) return "its checkpoint is of code " + ck.code_version;
    if (io::parse_scene(ck.scene_toml, {}, checkpoint.string()).source_text != scene.source_text)
      return "its checkpoint is of another scene";
    const core::UnitSystem u = core::reduced_units(scene);
    if (ck.state.time >= (scene.run.equilibration + scene.run.duration) / u.time * (1.0 - 1e-12))
      return "its checkpoint is at the run's end, but the run has no record";
  } catch (const std::exception& e) {
    return std::string("its checkpoint cannot be read: ") + e.what();
  }
  return "";
}

}  // namespace

SweepAxis parse_axis(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("--vary '" + text + "': expected key=v1,v2,... or key=start:stop:count");
  SweepAxis a;
  a.key = text.substr(0, eq);
  const std::string rest = text.substr(eq + 1);
  if (auto r = linear_range(rest)) a.values = *r;
  else a.values = split_values(rest);
  for (const auto& v : a.values)
    if (v.empty()) throw std::invalid_argument("--vary '" + text + "': an empty value");
  return a;
}

std::vector<SweepPoint> plan_sweep(const SweepOptions& opt) {
  if (opt.axes.empty()) throw std::invalid_argument("granular sweep needs at least one --vary key=v1,v2,...");
  for (std::size_t i = 0; i < opt.axes.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (opt.axes[i].key == opt.axes[j].key)
        throw std::invalid_argument("--vary " + opt.axes[i].key + " is given twice");
  std::size_t count = 1;
  for (const auto& a : opt.axes) count *= a.values.size();
  if (count > 100000) throw std::invalid_argument("the sweep has " + std::to_string(count) + " points (at most 100000)");
  std::vector<SweepPoint> points;
  std::vector<std::size_t> idx(opt.axes.size(), 0);
  const int width = count > 1000 ? static_cast<int>(std::to_string(count - 1).size()) : 3;
  for (std::size_t p = 0; p < count; ++p) {
    SweepPoint pt;
    char num[16];
    std::snprintf(num, sizeof num, "%0*zu", width, p);
    pt.name = num;
    std::vector<io::Override> overrides = opt.sets;
    for (std::size_t a = 0; a < opt.axes.size(); ++a) {
      const std::string& v = opt.axes[a].values[idx[a]];
      pt.values.emplace_back(opt.axes[a].key, v);
      overrides.push_back(io::parse_override(opt.axes[a].key + "=" + v));
      pt.name += '_';
      pt.name += name_part(opt.axes[a].key, v);
    }
    try {
      pt.scene = io::load_scene(opt.scene_path, overrides);
    } catch (const std::exception& e) {
      std::string at;
      for (const auto& [k, v] : pt.values) at += (at.empty() ? "" : ", ") + k + "=" + v;
      throw std::runtime_error("sweep point " + pt.name + " (" + at + "): " + e.what());
    }
    pt.key = validation::fnv1a_hex(pt.scene.source_text + "\ncode " + opt.code_version);
    points.push_back(std::move(pt));
    for (std::size_t a = opt.axes.size(); a-- > 0;) {  // the last axis changes fastest
      if (++idx[a] < opt.axes[a].values.size()) break;
      idx[a] = 0;
    }
  }
  return points;
}

SweepResult run_sweep(const SweepOptions& opt, std::ostream& log) {
  const auto t0 = Clock::now();
  const std::vector<SweepPoint> points = plan_sweep(opt);
  const json plan = plan_json(opt, points);
  const distributed::ProcessGroup& group = distributed::process_group();
  const fs::path out(opt.out_dir), runs = out / "runs";
  distributed::on_root_then_share([&] {
    check_out_dir(opt, plan);
    fs::create_directories(runs);
  });

  SweepResult result;
  result.points = static_cast<int>(points.size());
  std::vector<json> records(points.size());
  std::vector<std::string> status(points.size(), "not run");
  std::vector<std::size_t> todo;
  std::mutex mutex;  // the log
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::optional<json> r = opt.force ? std::nullopt : read_json_record(runs / (points[i].name + ".json"));
    if (r && r->value("key", "") == points[i].key && r->contains("summary")) {
      records[i] = std::move(*r);
      status[i] = "cached";
      ++result.cached;
    } else {
      if (r && group.root() && r->contains("code_version") && (*r)["code_version"] != opt.code_version)
        log << "[sweep] point " << points[i].name << " was run by code " << (*r)["code_version"].get<std::string>()
            << "; running it again with " << opt.code_version << "\n";
      todo.push_back(i);
    }
  }
  if (group.root()) {
    write_json_record(out / "plan.json", plan);
    log << "[sweep] " << points.size() << " points (" << result.cached << " cached, " << todo.size()
        << " to run, " << opt.jobs << " at once" << (group.size > 1 ? " on each of " + std::to_string(group.size) + " ranks" : "")
        << "), output " << opt.out_dir << "\n"
        << std::flush;
  }

  std::vector<distributed::FarmTask> tasks;
  for (const std::size_t i : todo) tasks.push_back({points[i].name, points[i].name, estimate_run_cost(points[i].scene), -1});
  const distributed::Execute execute = [&](std::size_t t, const distributed::Placement& where)
      -> std::optional<std::string> {
    const SweepPoint& p = points[todo[t]];
    {
      std::lock_guard<std::mutex> lock(mutex);
      log << "[sweep] start " << p.name;
      if (where.size > 1) log << " on rank " << where.rank << " (" << where.host << ")";
      log << "\n" << std::flush;
    }
    RunOptions ro;
    ro.out_dir = (runs / p.name).string();
    ro.code_version = opt.code_version;
    const fs::path checkpoint = runs / p.name / "checkpoint.h5";
    if (const std::string why = resumable(checkpoint, p.scene, opt); why.empty()) {
      ro.resume_from = checkpoint.string();  // a run that was stopped (SIGTERM, a time limit)
      std::lock_guard<std::mutex> lock(mutex);
      log << "[sweep] " << p.name << ": continuing from its checkpoint\n" << std::flush;
    } else {
      ro.force = true;  // no record: whatever is there is a run that did not finish
      if (fs::exists(checkpoint)) {
        std::lock_guard<std::mutex> lock(mutex);
        log << "[sweep] " << p.name << ": starting afresh (" << why << ")\n" << std::flush;
      }
    }
    core::Scene scene = p.scene;
    scene.output.progress_interval_s = opt.progress_interval_s;
    ro.message_sink = [&](const std::string& line) {
      std::lock_guard<std::mutex> lock(mutex);
      log << "[sweep] " << p.name << ": " << line << std::flush;
    };
    const RunResult r = run_scene(scene, ro);
    if (r.interrupted) return std::nullopt;
    json rec = {{"summary", json::parse(r.summary_json)}};
    if (where.size > 1) rec["rank"] = {{"rank", where.rank}, {"ranks", where.size}, {"host", where.host}};
    return rec.dump();
  };
  const distributed::OnOutcome on_outcome = [&](std::size_t t, const distributed::TaskOutcome& o) {
    const std::size_t i = todo[t];
    const SweepPoint& p = points[i];
    std::lock_guard<std::mutex> lock(mutex);
    status[i] = distributed::status_name(o.status);
    if (o.status == distributed::TaskStatus::kInterrupted) result.interrupted = true;
    if (o.status == distributed::TaskStatus::kFailed || o.status == distributed::TaskStatus::kLost) {
      ++result.failed;
      records[i] = {{"error", o.text}};
      log << "[sweep] " << p.name << " " << status[i] << ": " << o.text << "\n" << std::flush;
    }
    if (o.status != distributed::TaskStatus::kDone) return;
    json rec = json::parse(o.text);
    rec["key"] = p.key;
    rec["name"] = p.name;
    json values = json::object();
    for (const auto& [k, v] : p.values) values[k] = v;
    rec["values"] = values;
    rec["code_version"] = opt.code_version;
    rec["wall_s"] = o.wall_s;
    rec["attempts"] = o.attempts;
    write_json_record(runs / (p.name + ".json"), rec);
    records[i] = std::move(rec);
    ++result.executed;
    log << "[sweep] done  " << p.name << " (" << result.executed << "/" << todo.size() << ") in " << hms(o.wall_s);
    const json& s = records[i]["summary"];
    if (s.contains("T_star") && s["T_star"].is_number()) log << ", T* = " << s["T_star"].get<double>();
    log << " (sweep elapsed " << hms(seconds_since(t0)) << ")\n" << std::flush;
  };
  distributed::FarmOptions fo;
  fo.threads = std::max(1, opt.jobs);
  fo.rank_timeout_s = opt.rank_timeout_s;
  fo.claim_dir = runs.string();
  fo.say = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex);
    log << "[sweep] " << line << "\n" << std::flush;
  };
  (void)distributed::run_farm(tasks, execute, on_outcome, fo);
  if (!group.root()) {
    result.worker = true;
    return result;
  }

  // ---- the tables: every point, done or not ----
  std::vector<std::string> columns;  // scalar summary fields, union in first-seen order
  for (const auto& r : records)
    if (r.contains("summary"))
      for (const auto& [k, v] : scalars(r["summary"]))
        if (std::find(columns.begin(), columns.end(), k) == columns.end()) columns.push_back(k);
  json table = json::array();
  std::ostringstream csv, text;
  csv << "# granular sweep, code " << opt.code_version << ", scene " << opt.scene_path;
  for (const auto& [k, v] : opt.sets) csv << " --set " << k << "=" << v;
  csv << " (every point's resolved scene: plan.json)\npoint,status";
  for (const auto& a : opt.axes) csv << "," << csv_value(a.key);
  for (const auto& c : columns) csv << "," << csv_value(c);
  csv << "\n";
  char line[512];
  std::snprintf(line, sizeof line, "%-40s %-12s %14s %12s %10s\n", "point", "status", "T*", "+- error", "wall s");
  text << line << std::string(92, '-') << "\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SweepPoint& p = points[i];
    json row = {{"name", p.name}, {"status", status[i]}};
    json values = json::object();
    for (const auto& [k, v] : p.values) values[k] = v;
    row["values"] = values;
    csv << p.name << "," << csv_value(status[i]);
    for (const auto& [k, v] : p.values) csv << "," << csv_value(v);
    const json* s = records[i].contains("summary") ? &records[i]["summary"] : nullptr;
    if (s) row["summary"] = *s;
    if (records[i].contains("error")) row["error"] = records[i]["error"];
    for (const auto& c : columns) {
      csv << ",";
      if (s && s->contains(c) && ((*s)[c].is_number() || (*s)[c].is_boolean())) {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", (*s)[c].is_boolean() ? ((*s)[c].get<bool>() ? 1.0 : 0.0) : (*s)[c].get<double>());
        csv << buf;
      }
    }
    csv << "\n";
    table.push_back(row);
    auto num = [&](const char* k) { return s && s->contains(k) && (*s)[k].is_number() ? (*s)[k].get<double>() : NAN; };
    std::snprintf(line, sizeof line, "%-40s %-12s %14.6g %12.3g %10.1f\n", p.name.c_str(), status[i].c_str(),
                  num("T_star"), num("T_star_err"),
                  records[i].is_object() ? records[i].value("wall_s", NAN) : NAN);
    text << line;
  }
  write_json_record(out / "sweep.json", {{"code_version", opt.code_version}, {"plan", "plan.json"},
                                         {"scene_path", opt.scene_path}, {"points", table}});
  io::write_text_file_atomically((out / "sweep.csv").string(), csv.str());
  result.table = text.str();
  return result;
}

}  // namespace granular::compare
