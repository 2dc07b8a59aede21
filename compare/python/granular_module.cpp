/// @file granular_module.cpp
/// The Python module `granular` (pybind11): the same entry points as the CLI, in-process.
///
///   granular.theory.<quantity>(phi, e=0.93, **options) -> {column: ndarray}
///       every quantity of compare/theory_quantities (temperature, stresses, diffusion, mixture),
///       phi and e broadcast as NumPy arrays, evaluated in C++ by the code behind
///       `granular theory <quantity>`; options as on the command line ('-' written '_').
///   granular.Scene(path, overrides=None), granular.Scene.from_toml(text, overrides=None)
///       a validated scene; overrides {"particles.count": 2000, "particles.diameter": "4.8 mm"}
///       are the CLI's --set; bad input raises granular.SceneError (a ValueError) whose `key`
///       names the scene key and whose message is the CLI's.
///   granular.run(scene, out=None, progress=True) -> summary dict
///       runs either engine in the calling process with the GIL released. Ctrl-C stops the run
///       the way SIGINT stops `granular run` (final checkpoint in `out`, resumable) and then
///       raises KeyboardInterrupt.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <csignal>
#include <cstdint>
#include <string>
#include <vector>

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

/// The options of one quantity from Python keyword arguments.
compare::QuantityArgs quantity_args(const compare::Quantity& q, const py::kwargs& kwargs) {
  compare::QuantityArgs a;
  for (const compare::QuantityOption& o : q.options)
    if (o.kind == compare::QuantityOption::Kind::kChoice) a.choices[o.name] = o.default_text;
  for (const auto& [k, v] : kwargs) {
    std::string name = py::str(k).cast<std::string>();
    for (char& c : name)
      if (c == '_') c = '-';
    const compare::QuantityOption* found = nullptr;
    for (const compare::QuantityOption& o : q.options)
      if (o.name == name && o.kind != compare::QuantityOption::Kind::kPoint) found = &o;
    if (found == nullptr) {
      std::string names;
      for (const compare::QuantityOption& o : q.options)
        if (o.kind != compare::QuantityOption::Kind::kPoint) {
          std::string n = o.name;
          for (char& c : n)
            if (c == '-') c = '_';
          names += (names.empty() ? "" : ", ") + n;
        }
      throw py::type_error(q.name + "() got an unexpected keyword argument '" + py::str(k).cast<std::string>() +
                           "' (options: " + names + ")");
    }
    if (found->kind == compare::QuantityOption::Kind::kChoice)
      a.choices[found->name] = py::str(v).cast<std::string>();
    else
      a.numbers[found->name] = v.cast<double>();
  }
  return a;
}

std::string docstring(const compare::Quantity& q) {
  std::string d = q.name + "(phi, e=0.93, **options) -> dict of NumPy arrays, one per column\n\n" + q.help +
                  "\n\nphi and e broadcast against each other. Options:\n";
  for (const compare::QuantityOption& o : q.options) {
    if (o.kind == compare::QuantityOption::Kind::kPoint) continue;
    std::string n = o.name;
    for (char& c : n)
      if (c == '-') c = '_';
    d += "  " + n + ": " + o.help + (o.default_text.empty() ? "" : " (default " + o.default_text + ")") + "\n";
  }
  return d + "\nThe same code as `granular theory " + q.name + " --json`.";
}

py::dict evaluate(const compare::Quantity& q, const py::object& phi, const py::object& e, const py::kwargs& kwargs) {
  compare::QuantityArgs a = quantity_args(q, kwargs);
  const py::module_ np = py::module_::import("numpy");
  const py::tuple both = np.attr("broadcast_arrays")(np.attr("asarray")(phi, "float64"), np.attr("asarray")(e, "float64"));
  const auto p = np.attr("ascontiguousarray")(both[0]).cast<py::array_t<double>>();
  const auto r = np.attr("ascontiguousarray")(both[1]).cast<py::array_t<double>>();
  const std::size_t n = static_cast<std::size_t>(p.size());
  a.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) a.points.emplace_back(p.data()[i], r.data()[i]);
  compare::QuantityTable t;
  {
    py::gil_scoped_release release;
    t = q.evaluate(a);
  }
  const auto shape = both[0].attr("shape").cast<std::vector<py::ssize_t>>();  // 0-d for scalars
  py::dict out;
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    py::array_t<double> col(shape);
    double* dst = col.mutable_data();
    for (std::size_t i = 0; i < n; ++i) dst[i] = t.rows[i][c];
    out[py::str(t.columns[c])] = col;
  }
  return out;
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
  for (const compare::Quantity& q : compare::point_quantities()) {
    theory.def(
        q.name.c_str(),
        [&q](const py::object& phi, const py::object& e, const py::kwargs& kwargs) { return evaluate(q, phi, e, kwargs); },
        docstring(q).c_str(), py::arg("phi"), py::arg("e") = 0.93);
  }

  py::class_<PythonScene>(m, "Scene", "A validated scene (README 'Scene files')")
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

  m.def("run", &run, py::arg("scene"), py::arg("out") = py::none(), py::arg("progress") = true,
        py::arg("force") = false,
        "Runs the scene (either engine) in this process and returns summary.json as a dict. With "
        "out, writes the run's files there (an existing directory with files needs force=True). "
        "Ctrl-C stops the run with a final checkpoint and raises KeyboardInterrupt.");
}
