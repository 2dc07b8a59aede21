/// @file granular_module.cpp
/// The Python module `granular` (pybind11): the same entry points as the CLI, in-process.
///
///   granular.theory.<quantity>(*rows, **options) -> {column: ndarray}
///       every quantity of `granular theory` (compare/theory_quantities: temperature, stresses,
///       diffusion, mixture, mixing, drift_diffusion, contact, cooling); the row arguments (phi,
///       e; z; V; t) broadcast as NumPy arrays, evaluated in C++ by the code behind
///       `granular theory <quantity>`; options as on the command line ('-' written '_').
///   granular.Scene(path, overrides=None), granular.Scene.from_toml(text, overrides=None)
///       a validated scene; overrides {"particles.count": 2000, "particles.diameter": "4.8 mm"}
///       are the CLI's --set; bad input raises granular.SceneError (a ValueError) whose `key`
///       names the scene key and whose message is the CLI's.
///   granular.analyze(source, observable, **options) -> dict
///       `granular analyze SOURCE OBSERVABLE --json` (compare/offline_analysis.hpp): a trajectory
///       (profiles, pdf, q6, msd, mixing, sk, export) or a signal (pdf, cwt); numeric lists of
///       the JSON become NumPy arrays.
///   granular.contact(**options) -> dict
///       `granular contact` (compare/contact_harness.hpp); the force-time curve as arrays.
///   granular.run(scene, out=None, progress=True) -> summary dict
///       runs either engine in the calling process with the GIL released. Ctrl-C stops the run
///       the way SIGINT stops `granular run` (final checkpoint in `out`, resumable) and then
///       raises KeyboardInterrupt.
#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <csignal>
#include <string>
#include <vector>

#include "compare/contact_harness.hpp"
#include "compare/offline_analysis.hpp"
#include "compare/run_driver.hpp"
#include "compare/theory_quantities.hpp"
#include "sim/core/error.hpp"
#include "sim/core/interrupt.hpp"
#include "sim/core/scene.hpp"
#include "sim/io/scene_file.hpp"

namespace granular::cli {
const char* code_version();  // compare/cli/version.cmake
}

namespace py = pybind11;
using namespace granular;

namespace {

/// A Python value as the TOML text of a --set override: str -> a TOML string, bool, int,
/// float (shortest round trip), list or tuple -> an array.
std::string toml_value(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) {
    const double d = v.cast<double>();
    if (std::isnan(d)) return "nan";
    if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
    return py::repr(v).cast<std::string>();
  }
  if (py::isinstance<py::str>(v)) return py::module_::import("json").attr("dumps")(v).cast<std::string>();
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string out = "[";
    for (const py::handle item : v) out += (out.size() > 1 ? ", " : "") + toml_value(item);
    return out + "]";
  }
  throw py::type_error("scene override value " + py::repr(v).cast<std::string>() +
                       ": use a str, bool, int, float or a list of them");
}

std::vector<io::Override> overrides_of(const py::object& overrides) {
  std::vector<io::Override> out;
  if (overrides.is_none()) return out;
  for (const auto& [k, v] : overrides.cast<py::dict>()) out.emplace_back(py::str(k).cast<std::string>(), toml_value(v));
  return out;
}

/// An option's keyword in Python: the command-line name with '_' for '-'.
std::string python_name(std::string n) {
  for (char& c : n)
    if (c == '-') c = '_';
  return n;
}

/// The command-line name of a Python keyword.
std::string cli_name(std::string n) {
  for (char& c : n)
    if (c == '_') c = '-';
  return n;
}

std::string docstring(const compare::Quantity& q) {
  std::string rows, d;
  for (const compare::QuantityOption& o : q.options) {
    const std::string n = python_name(o.name);
    if (o.kind == compare::QuantityOption::Kind::kSweep)
      rows += (rows.empty() ? "" : ", ") + n + (o.default_text.empty() ? "" : "=" + o.default_text);
    d += "  " + n + ": " + o.help + (o.default_text.empty() ? "" : " (default " + o.default_text + ")") + "\n";
  }
  return q.name + "(" + rows + (rows.empty() ? "" : ", ") + "**options) -> dict of NumPy arrays, one per column\n\n" +
         q.help + "\n\nThe row arguments broadcast against each other (a default written as a range is that "
         "range). Arguments:\n" + d + "\nThe same code as `granular theory " + q.name + " --json`.";
}

/// granular.theory.<quantity>(*rows, **options): the row arguments positionally or by name, as
/// NumPy arrays broadcast against each other; every other option by name ('-' written '_').
py::dict evaluate(const compare::Quantity& q, const py::args& args, const py::kwargs& kwargs) {
  using Kind = compare::QuantityOption::Kind;
  const py::module_ np = py::module_::import("numpy");
  compare::QuantityArgs a;
  std::vector<const compare::QuantityOption*> sweeps;
  for (const compare::QuantityOption& o : q.options)
    if (o.kind == Kind::kSweep) sweeps.push_back(&o);
  if (args.size() > sweeps.size())
    throw py::type_error(q.name + "() takes at most " + std::to_string(sweeps.size()) + " positional arguments");
  std::map<std::string, py::object> given;
  for (std::size_t i = 0; i < args.size(); ++i) given[sweeps[i]->name] = args[i];
  for (const auto& [k, v] : kwargs) {
    const std::string name = cli_name(py::str(k).cast<std::string>());
    bool known = false;
    for (const compare::QuantityOption& o : q.options) known = known || o.name == name;
    if (!known) {
      std::string names;
      for (const compare::QuantityOption& o : q.options) names += (names.empty() ? "" : ", ") + python_name(o.name);
      throw py::type_error(q.name + "() got an unexpected keyword argument '" + py::str(k).cast<std::string>() +
                           "' (arguments: " + names + ")");
    }
    if (given.count(name)) throw py::type_error(q.name + "() got multiple values for '" + python_name(name) + "'");
    given[name] = py::reinterpret_borrow<py::object>(v);
  }
  py::list arrays;
  for (const compare::QuantityOption& o : q.options) {
    const auto it = given.find(o.name);
    const bool has = it != given.end();
    if (!has && (o.required || (o.kind == Kind::kSweep && o.default_text.empty())))
      throw py::type_error(q.name + "() missing required argument '" + python_name(o.name) + "'");
    switch (o.kind) {
      case Kind::kSweep: {
        // A default of one value is a scalar (it broadcasts to the other rows' shape).
        py::object value = has ? it->second : py::none();
        if (!has) {
          const std::vector<double> d = compare::parse_values(o.default_text, "--" + o.name);
          value = d.size() == 1 ? py::object(py::float_(d[0])) : py::object(py::cast(d));
        }
        arrays.append(np.attr("asarray")(value, "float64"));
        break;
      }
      case Kind::kList:
        a.lists[o.name] = has ? np.attr("ravel")(np.attr("asarray")(it->second, "float64")).cast<std::vector<double>>()
                              : compare::parse_values(o.default_text, "--" + o.name);
        break;
      case Kind::kNumber:
        if (has)
          a.numbers[o.name] = it->second.cast<double>();
        else if (!o.default_text.empty())
          a.numbers[o.name] = std::stod(o.default_text);
        break;
      case Kind::kChoice:
        a.choices[o.name] = has ? py::str(it->second).cast<std::string>() : o.default_text;
        break;
      case Kind::kText:
        if (has) a.choices[o.name] = py::str(it->second).cast<std::string>();
        break;
      case Kind::kFlag:
        a.flags[o.name] = has && it->second.cast<bool>();
        break;
    }
  }
  std::vector<py::ssize_t> shape;
  if (!sweeps.empty()) {
    const py::tuple both = np.attr("broadcast_arrays")(*arrays);
    shape = both[0].attr("shape").cast<std::vector<py::ssize_t>>();  // 0-d for scalars
    std::vector<py::array_t<double>> flat;
    for (const py::handle b : both) flat.push_back(np.attr("ascontiguousarray")(b).cast<py::array_t<double>>());
    const auto n = static_cast<std::size_t>(flat.front().size());
    a.points.assign(n, std::vector<double>(flat.size()));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < flat.size(); ++k) a.points[i][k] = flat[k].data()[i];
  }
  compare::QuantityTable t;
  {
    py::gil_scoped_release release;
    t = q.evaluate(a);
  }
  const auto columns = [&np](const compare::QuantityTable& table, const std::vector<py::ssize_t>& table_shape) {
    py::dict out;
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      py::array_t<double> col(table_shape);
      double* dst = col.mutable_data();
      for (std::size_t i = 0; i < table.rows.size(); ++i) dst[i] = table.rows[i][c];
      out[py::str(table.columns[c])] = col;
    }
    return out;
  };
  // Without row arguments (drift-diffusion) the rows are the table's own (z cells).
  py::dict out = columns(t, sweeps.empty() ? std::vector<py::ssize_t>{static_cast<py::ssize_t>(t.rows.size())} : shape);
  if (!t.more.empty()) {
    py::list more;
    for (const auto& m : t.more) more.append(columns(m, {static_cast<py::ssize_t>(m.rows.size())}));
    out["more"] = more;
  }
  return out;
}

/// JSON text as Python objects, numeric (nested, rectangular) lists as float64 NumPy arrays.
py::object with_arrays(const std::string& json_text) {
  static const char* code = R"(
import json as _json
import numpy as _np
def _numeric(x):
    if isinstance(x, bool) or x is None:
        return False
    if isinstance(x, (int, float)):
        return True
    return isinstance(x, list) and len(x) > 0 and all(_numeric(v) for v in x)
def _convert(x):
    if isinstance(x, dict):
        return {k: _convert(v) for k, v in x.items()}
    if isinstance(x, list):
        if _numeric(x):
            try:
                return _np.asarray(x, dtype=float)
            except ValueError:  # ragged
                pass
        return [_convert(v) for v in x]
    return x
def _with_arrays(text):
    return _convert(_json.loads(text))
)";
  static py::object convert = [] {
    py::dict scope;
    py::exec(code, scope);
    return scope["_with_arrays"];
  }();
  return convert(json_text);
}

/// granular.analyze keyword arguments: the options of compare::analyze_options() by their
/// Python names (the CLI's with '_' for '-'; --from and --to are t_from and t_to).
compare::AnalyzeArgs analyze_args(const std::string& source, const std::string& observable, const py::kwargs& kw) {
  compare::AnalyzeArgs a;
  a.file = source;
  a.observable = observable;
  for (const auto& [k, v] : kw) {
    const std::string n = py::str(k).cast<std::string>();
    const compare::AnalyzeOption* found = nullptr;
    for (const compare::AnalyzeOption& o : compare::analyze_options())
      if (o.python_name == n) found = &o;
    if (found == nullptr) {
      std::string names;
      for (const compare::AnalyzeOption& o : compare::analyze_options())
        names += (names.empty() ? "" : ", ") + o.python_name;
      throw py::type_error("analyze() got an unexpected keyword argument '" + n + "' (options: " + names + ")");
    }
    switch (found->kind) {
      case compare::AnalyzeOption::Kind::kCount: found->count(a) = v.cast<std::size_t>(); break;
      case compare::AnalyzeOption::Kind::kNumber: found->number(a) = v.cast<double>(); break;
      case compare::AnalyzeOption::Kind::kText: found->text(a) = py::str(v).cast<std::string>(); break;
      case compare::AnalyzeOption::Kind::kFlag: found->flag(a) = v.cast<bool>(); break;
    }
  }
  return a;
}

py::object analyze(const std::string& source, const std::string& observable, const py::kwargs& kw) {
  const compare::AnalyzeArgs a = analyze_args(source, observable, kw);
  compare::AnalysisOutput out;
  {
    py::gil_scoped_release release;
    out = compare::analyze(a);
  }
  return with_arrays(out.json);
}

/// granular.contact: the options of `granular contact` ('-' written '_'), and curve=True.
py::object contact(const py::kwargs& kw) {
  dem::BinaryCollisionSetup setup = compare::default_contact_setup();
  setup.record_curve = true;
  for (const auto& [k, v] : kw) {
    const std::string keyword = py::str(k).cast<std::string>();
    if (keyword == "curve") {
      setup.record_curve = v.cast<bool>();
      continue;
    }
    const std::string n = cli_name(keyword);
    const compare::ContactOption* found = nullptr;
    for (const compare::ContactOption& o : compare::contact_options())
      if (o.name == n) found = &o;
    if (found == nullptr) {
      std::string names;
      for (const compare::ContactOption& o : compare::contact_options()) names += python_name(o.name) + ", ";
      throw py::type_error("contact() got an unexpected keyword argument '" + py::str(k).cast<std::string>() +
                           "' (options: " + names + "curve)");
    }
    switch (found->kind) {
      case compare::ContactOption::Kind::kNumber: found->number(setup) = v.cast<double>(); break;
      case compare::ContactOption::Kind::kText: found->text(setup) = v.cast<std::string>(); break;
      case compare::ContactOption::Kind::kFlag: found->flag(setup) = v.cast<bool>(); break;
    }
  }
  std::string text;
  {
    py::gil_scoped_release release;
    const dem::BinaryCollisionResult r = compare::simulate_contact(setup);
    text = compare::contact_json(r, setup, setup.record_curve);
  }
  py::dict d = py::module_::import("json").attr("loads")(text);
  if (d.contains("curve")) {  // a list of samples -> a dict of columns
    py::dict columns;
    const py::list samples = d["curve"];
    const py::module_ np = py::module_::import("numpy");
    for (const char* c : {"t", "delta", "fn", "fx", "fy", "fz"}) {
      py::list values;
      for (const py::handle sample : samples) values.append(sample[c]);
      columns[c] = np.attr("asarray")(values, "float64");
    }
    d["curve"] = columns;
  }
  return d;
}

struct PythonScene {
  core::Scene scene;
};

PythonScene make_scene(const std::string& path, const py::object& overrides, bool from_text) {
  const std::vector<io::Override> o = overrides_of(overrides);
  return {from_text ? io::parse_scene(path, o) : io::load_scene(path, o)};
}

/// SIGINT and SIGTERM stop the run (core::request_interrupt) while it runs; Python's handlers
/// are restored afterwards.
class InterruptScope {
 public:
  InterruptScope() {
    core::clear_interrupt();
    struct sigaction sa {};
    sa.sa_handler = [](int) { core::request_interrupt(); };
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
  ~InterruptScope() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

py::object run(const PythonScene& s, const py::object& out, bool progress, bool force) {
  compare::RunOptions opt;
  opt.out_dir = out.is_none() ? "" : py::str(out).cast<std::string>();
  opt.quiet = !progress;
  opt.force = force;
  opt.code_version = cli::code_version();
  // Progress lines and warnings go to Python's sys.stderr (a notebook shows them; the process's
  // own stderr it does not); the run releases the GIL, so the sink takes it back per line.
  opt.message_sink = [](const std::string& line) {
    py::gil_scoped_acquire hold;
    const py::object err = py::module_::import("sys").attr("stderr");
    err.attr("write")(line);
    err.attr("flush")();
  };
  compare::RunResult r;
  bool stopped_early = false;
  {
    InterruptScope scope;
    py::gil_scoped_release release;
    try {
      r = compare::run_scene(s.scene, opt);
    } catch (const core::Interrupted&) {
      stopped_early = true;
    }
  }
  if (stopped_early || r.interrupted) {
    core::clear_interrupt();
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  return py::module_::import("json").attr("loads")(r.summary_json);
}

}  // namespace

PYBIND11_MODULE(granular, m) {
  m.doc() = "granular: simulations of sheared granular flows checked against kinetic theory";
  m.attr("__version__") = cli::code_version();

  static py::exception<core::SceneError> scene_error(m, "SceneError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const core::SceneError& e) {
      // The exception object carries the scene key: err.key == "particles.count".
      py::object value = py::reinterpret_borrow<py::object>(scene_error.ptr())(e.what());
      value.attr("key") = e.key();
      PyErr_SetObject(scene_error.ptr(), value.ptr());
    }
  });

  py::module_ theory = m.def_submodule("theory", "Kinetic theory of steady simple shear (granular theory)");
  for (const compare::Quantity& q : compare::theory_quantities()) {
    theory.def(
        q.name == "drift-diffusion" ? "drift_diffusion" : q.name.c_str(),
        [&q](const py::args& args, const py::kwargs& kwargs) { return evaluate(q, args, kwargs); },
        docstring(q).c_str());
  }

  py::class_<PythonScene>(m, "Scene", "A validated scene (data/scenes/README.md)")
      .def(py::init([](const std::string& path, const py::object& overrides) { return make_scene(path, overrides, false); }),
           py::arg("path"), py::arg("overrides") = py::none(),
           "Loads a scene file; overrides is a dict of dotted keys (the CLI's --set)")
      .def_static(
          "from_toml", [](const std::string& text, const py::object& overrides) { return make_scene(text, overrides, true); },
          py::arg("text"), py::arg("overrides") = py::none(), "A scene from TOML text")
      .def_property_readonly("toml", [](const PythonScene& s) { return s.scene.source_text; },
                             "the resolved scene source (as recorded in every output)")
      .def_property_readonly("name", [](const PythonScene& s) { return s.scene.name; })
      .def_property_readonly("seed", [](const PythonScene& s) { return s.scene.seed; })
      .def_property_readonly("engine", [](const PythonScene& s) {
        return s.scene.engine == core::EngineKind::kDem ? "dem" : "edmd";
      })
      .def_property_readonly("count", [](const PythonScene& s) { return s.scene.particles.count; },
                             "particles.count");

  m.def("analyze", &analyze, py::arg("source"), py::arg("observable"),
        "granular analyze SOURCE OBSERVABLE --json as a dict (numeric lists as NumPy arrays): "
        "SOURCE a run's trajectory.h5 (profiles, pdf, q6, msd, mixing, sk, export) or a signal, "
        "FILE.csv or observables.h5:NAME[k] (pdf, cwt). Options as on the command line with '_' "
        "for '-'; --from/--to are t_from/t_to.");
  m.def("contact", &contact,
        "granular contact --json as a dict: one binary collision with the DEM contact laws (SI "
        "units); options as on the command line with '_' for '-' (normal, tangential, integrator, "
        "speed, wall, kn, hertz_kn, hertz_damping, restitution, mu, dt, ...), curve=False omits "
        "the force-time curve, which is otherwise a dict of arrays t, delta, fn, fx, fy, fz.");
  m.def("run", &run, py::arg("scene"), py::arg("out") = py::none(), py::arg("progress") = true,
        py::arg("force") = false,
        "Runs the scene (either engine) in this process and returns summary.json as a dict. With "
        "out, writes the run's files there (an existing directory with files needs force=True). "
        "Ctrl-C stops the run with a final checkpoint and raises KeyboardInterrupt.");
}
