// gearvib._lumped: the scene, the lumped model's modes, forced response and sweeps for Python.
// It links gearvib::lumped only, so that importing gearvib never loads deal.II or Gmsh.
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "common.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/lumped/classify.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/scene_template.hpp"
#include "gearvib/lumped/response.hpp"
#include "gearvib/lumped/scene_path.hpp"
#include "gearvib/lumped/sweep.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/lumped/write_modes.hpp"

namespace gearvib::python {
namespace {

/// The modes of a scene as `gearvib modes` computes them, kept whole so that the arrays
/// Python sees are views of it.
struct PyModes {
  std::string title, source;
  lumped::System system;
  lumped::ModalResult modes;
  std::vector<lumped::ModeClass> classes;
  int n_rigid_shafts = 0;

  io::ModesReport report() const { return {title, source, &system, &modes, &classes, n_rigid_shafts}; }
};

/// The response of a scene, as `gearvib response` computes it.
struct PyResponse {
  Eigen::VectorXd x_hz;
  std::string axis;
  double damping = 0.0;
  lumped::ResponseCurves curves;
};

/// The scene, or io::InputError naming its file and the first rule it breaks (after set()).
const lumped::Scene& checked(const PyScene& s) {
  if (const auto issue = lumped::first_validation_issue(s.scene)) throw io::InputError(s.path + ": " + issue->sentence);
  return s.scene;
}

template <typename Enum>
Enum enum_option(const std::string& keyword, const std::string& value) {
  return *lumped::from_string<Enum>(one_of(keyword, value, lumped::names<Enum>()));
}

/// A 1-based count or index keyword: nothing when None, else ≥ 1 (the programs' rule).
std::optional<int> at_least_one(const std::string& keyword, const std::optional<int>& value, const std::string& meaning) {
  if (value && *value < 1) throw io::InputError(keyword + " = " + std::to_string(*value) + ": must be >= 1 (" + meaning + ")");
  return value;
}

/// Sets the numeric key at `path` of the scene (scene_key()), or io::InputError naming the file.
void set_key(PyScene& s, const std::string& path, double value) {
  try {
    lumped::scene_key(s.scene, path).set(s.scene, value);
  } catch (const std::invalid_argument& e) {
    throw io::InputError(s.path + ": " + e.what(), path);
  }
}

/// The chain of `gearvib modes`: model, dense solve, Table-1 classification.
std::unique_ptr<PyModes> compute_modes(const PyScene& s, const std::optional<std::string>& shaft_model, bool raw_entries) {
  lumped::Scene scene = checked(s);
  if (shaft_model) scene = lumped::with_shaft_model(scene, enum_option<lumped::ShaftModel>("shaft_model", *shaft_model));
  auto r = std::make_unique<PyModes>();
  r->title = scene.title;
  r->source = s.path;
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  r->n_rigid_shafts = train.n_rigid_shafts();
  r->system = lumped::assemble(train);
  r->modes = lumped::solve_modes(r->system);
  lumped::ClassifyOptions classify;
  classify.arc_length = !raw_entries;
  if (r->modes.status != Status::failed) r->classes = lumped::classify_modes(r->system, r->modes, classify);
  return r;
}

/// gearvib.SolveError, set when the module is initialised.
py::handle solve_error_type;

py::object modal_status_checked(py::object result, const lumped::ModalResult& modes, const std::string& where) {
  report_status(py::reinterpret_borrow<py::object>(solve_error_type), modes.status, where + ": the modal solve failed: " + modes.message, where + ": " + modes.message);
  return result;
}

py::dict classification(const lumped::ModeClass& c) {
  py::dict d;
  d["dominant"] = c.dominant_name();
  d["rigid"] = c.rigid;
  py::dict share, locations;
  for (int f = 0; f < 4; ++f) {
    const char* family = lumped::to_string(static_cast<lumped::Family>(f));
    share[family] = c.energy_share[static_cast<std::size_t>(f)];
    py::list where;
    for (const auto& p : c.locations[static_cast<std::size_t>(f)]) where.append(py::make_tuple(p.location, p.out_of_phase));
    locations[family] = where;
  }
  d["energy_share"] = share;
  d["locations"] = locations;
  d["mesh_deflection"] = c.mesh_deflection;
  d["mesh_energy_share"] = c.mesh_energy_share;
  return d;
}

/// Mesh modes as Python dicts: [{mode (1-based, rigid-body modes counted), hz, mesh_share}].
py::list mesh_mode_list(const std::vector<lumped::MeshMode>& modes) {
  py::list out;
  for (const auto& m : modes) out.append(py::dict(py::arg("mode") = m.mode + 1, py::arg("hz") = m.hz, py::arg("mesh_share") = m.mesh_share));
  return out;
}

/// `values` of a sweep parameter: "FROM:TO:STEP" (as --set) or a sequence of numbers.
std::vector<double> sweep_values(const std::string& path, const py::handle& values) {
  if (py::isinstance<py::str>(values)) {
    try {
      return lumped::parse_range(values.cast<std::string>());
    } catch (const std::invalid_argument& e) {
      throw io::InputError("sets[" + path + "]: " + e.what());
    }
  }
  try {
    return values.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    throw io::InputError("sets[" + path + "]: must be 'FROM:TO:STEP' or a sequence of numbers");
  }
}

}  // namespace
}  // namespace gearvib::python

PYBIND11_MODULE(_lumped, m) {
  using namespace gearvib;
  using namespace gearvib::python;
  m.doc() = "gearvib's lumped model (Lim & Li): scenes, modes, forced response, sweeps";

  // The package's exceptions: a ValueError for bad input (the programs' exit 2), a RuntimeError
  // for a failed solve (their exit 1). Their text is the line the programs print.
  static py::exception<io::InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<std::runtime_error> solve_error(m, "SolveError", PyExc_RuntimeError);
  translate_input_errors(input_error);
  solve_error_type = solve_error;

  py::class_<PyScene>(m, "Scene", "A validated scene (docs/scene.md), read by read_scene()")
      .def_property_readonly("path", [](const PyScene& s) { return s.path; }, "the file it came from")
      .def_property_readonly("title", [](const PyScene& s) { return s.scene.title; })
      .def_property_readonly("n_meshes", [](const PyScene& s) { return s.scene.n_meshes(); })
      .def_property_readonly("material_only", [](const PyScene& s) { return s.scene.material_only; },
                             "a scene of [material] (and [fem]) alone, for free bodies of a mesh file")
      .def(
          "set",
          [](PyScene& s, const std::string& path, double value) -> PyScene& {
            set_key(s, path, value);
            return s;
          },
          py::arg("path"), py::arg("value"), py::return_value_policy::reference_internal,
          "Sets the numeric key at `path` (as `--set PATH=VALUE`: mesh[2].transmission_error.phase, rotation, "
          "countershaft[1].diameter, ...); returns the scene. The scene is checked when it is next solved.")
      .def("__setitem__", &set_key)
      .def("copy", [](const PyScene& s) { return PyScene(s); })
      .def("__copy__", [](const PyScene& s) { return PyScene(s); })
      .def("__deepcopy__", [](const PyScene& s, py::dict) { return PyScene(s); })
      .def("__repr__", [](const PyScene& s) {
        return "<gearvib.Scene '" + s.scene.title + "' from " + s.path + ", n = " + std::to_string(s.scene.n_meshes()) + ">";
      });

  // A valid scene that no gearbox has (lumped::plausibility_issues()) warns, as the programs do.
  const auto warned = [](PyScene s) {
    for (const auto& w : s.scene.warnings)
      if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 2) < 0) throw py::error_already_set();
    return s;
  };
  m.def(
      "read_scene",
      [warned](const std::string& path, bool free_bodies) {
        return warned(PyScene{io::read_scene(path, free_bodies ? io::SceneContent::transmission_or_material : io::SceneContent::transmission),
                              path});
      },
      py::arg("path"), py::arg("free_bodies") = false,
      "read_scene(path, free_bodies=False) -> Scene: reads and checks the scene file at `path` (docs/scene.md), as every "
      "program does; every error of the file in one InputError, one line each. A valid scene that no gearbox has (unequal "
      "modules on a mesh) warns with a UserWarning. free_bodies=True also takes [material] alone, as `gearvib fem --mesh`.");
  m.def(
      "parse_scene",
      [warned](const std::string& text, const std::string& name, bool free_bodies) {
        return warned(PyScene{io::parse_scene(text, name, free_bodies ? io::SceneContent::transmission_or_material : io::SceneContent::transmission),
                              name});
      },
      py::arg("text"), py::arg("name") = "<string>", py::arg("free_bodies") = false,
      "parse_scene(text, name='<string>', free_bodies=False) -> Scene: as read_scene(), from TOML text; `name` stands for "
      "the file in messages.");
  m.def(
      "scene_template",
      [](int meshes) { return lumped::scene_template(meshes); },
      py::arg("meshes") = 1,
      "scene_template(meshes=1) -> str: the annotated scene `gearvib init --meshes N` writes (every key with its unit, "
      "default and rule as a comment); parse_scene() reads it.");

  py::class_<PyModes>(m, "Modes", "Natural frequencies and mode shapes of the lumped model (gearvib modes)")
      .def_property_readonly("frequencies_hz", [](const PyModes& r) -> const Eigen::VectorXd& { return r.modes.frequencies_hz; },
                             py::return_value_policy::reference_internal, "Hz, ascending; 0 for the rigid-body modes")
      .def_property_readonly("eigenvalues", [](const PyModes& r) -> const Eigen::VectorXd& { return r.modes.eigenvalues; },
                             py::return_value_policy::reference_internal, "omega^2, rad^2/s^2")
      .def_property_readonly("shapes", [](const PyModes& r) -> const Eigen::MatrixXd& { return r.modes.shapes; },
                             py::return_value_policy::reference_internal,
                             "mass-normalised shapes, one column per mode, rows as `labels`")
      .def_property_readonly("full_shapes", [](const PyModes& r) { return Eigen::MatrixXd(lumped::expand(r.system, r.modes.shapes)); },
                             "the shapes on the full coordinates 12n+2 (+6 per extra shaft node), rows as `full_labels`")
      .def_property_readonly("labels", [](const PyModes& r) { return labels(r.system.coordinates); })
      .def_property_readonly("full_labels", [](const PyModes& r) { return labels(r.system.full_coordinates); })
      .def_property_readonly("n_rigid", [](const PyModes& r) { return r.modes.n_rigid; })
      .def("__repr__",
           [](const PyModes& r) {
             const auto& f = r.modes.frequencies_hz;
             const int n = static_cast<int>(f.size()), rigid = r.modes.n_rigid;
             return "<gearvib.Modes " + std::to_string(n) + " modes (" + std::to_string(rigid) + " rigid), " +
                    (n > rigid ? "mode " + std::to_string(rigid + 1) + " at " + io::format("%.6g", f(rigid)) + " Hz to mode " +
                                     std::to_string(n) + " at " + io::format("%.6g", f(n - 1)) + " Hz"
                               : std::string("no flexible mode")) +
                    ", " + to_string(r.modes.status) + ">";
           })
      .def_property_readonly("classification",
                             [](const PyModes& r) {
                               py::list out;
                               for (const auto& c : r.classes) out.append(classification(c));
                               return out;
                             },
                             "per mode: dominant family, energy shares, Table-1 locations, mesh shares")
      .def_property_readonly("status", [](const PyModes& r) { return std::string(to_string(r.modes.status)); })
      .def_property_readonly("message", [](const PyModes& r) { return r.modes.message; })
      .def_property_readonly("precision", [](const PyModes& r) { return r.modes.precision; })
      .def_property_readonly("min_digits", [](const PyModes& r) { return r.modes.min_digits; })
      .def_property_readonly("max_residual", [](const PyModes& r) { return r.modes.max_residual; })
      .def_property_readonly("orthogonality_error", [](const PyModes& r) { return r.modes.orthogonality_error; })
      .def("to_json", [](const PyModes& r) { return io::modes_json(r.report()); }, "the JSON of `gearvib modes --json`")
      .def("table", [](const PyModes& r) { return io::modes_table(r.report()); }, "the table `gearvib modes` prints")
      .def("__len__", [](const PyModes& r) { return r.modes.n_modes(); });

  m.def(
      "modes",
      [](const PyScene& scene, std::optional<std::string> shaft_model, bool raw_entries) {
        std::unique_ptr<PyModes> r = compute_modes(scene, shaft_model, raw_entries);
        const lumped::ModalResult& modes = r->modes;
        return modal_status_checked(py::cast(std::move(r)), modes, scene.path);
      },
      py::arg("scene"), py::arg("shaft_model") = py::none(), py::arg("raw_entries") = false,
      "modes(scene, shaft_model=None, raw_entries=False) -> Modes: the lumped model's natural frequencies, mode shapes and "
      "Table-1 classification, as `gearvib modes` (shaft_model 'timoshenko' or 'rigid' is --shaft-model). A failed solve "
      "raises SolveError; an inaccurate one warns.");
  // The C++ chain that modes() calls, timed in a loop (the Python-overhead benchmark).
  m.def(
      "_time_modes",
      [](const PyScene& scene, int repeats) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < repeats; ++k) compute_modes(scene, std::nullopt, false);
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / repeats;
      },
      py::arg("scene"), py::arg("repeats"));

  py::class_<PyResponse>(m, "Response", "Forced response to transmission error (gearvib response)")
      .def_property_readonly("x_hz", [](const PyResponse& r) -> const Eigen::VectorXd& { return r.x_hz; },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("axis", [](const PyResponse& r) { return r.axis; })
      .def_property_readonly("damping", [](const PyResponse& r) { return r.damping; })
      .def_property_readonly("magnitude", [](const PyResponse& r) -> const Eigen::MatrixXd& { return r.curves.magnitude; },
                             py::return_value_policy::reference_internal, "|Y|, one row per output, one column per x")
      .def_property_readonly("outputs",
                             [](const PyResponse& r) {
                               std::vector<std::string> out;
                               for (const auto& o : r.curves.outputs) out.push_back(o.label);
                               return out;
                             })
      .def_property_readonly("units",
                             [](const PyResponse& r) {
                               std::vector<std::string> out;
                               for (const auto& o : r.curves.outputs) out.push_back(o.unit);
                               return out;
                             })
      .def_property_readonly("peak", [](const PyResponse& r) { return r.curves.peak; })
      .def_property_readonly("peak_hz",
                             [](const PyResponse& r) {
                               std::vector<double> out;
                               for (int i : r.curves.peak_at) out.push_back(r.x_hz(i));
                               return out;
                             })
      .def_property_readonly("mesh_power", [](const PyResponse& r) { return r.curves.mesh_power; }, "W per mesh over the x range")
      .def_property_readonly("total_power", [](const PyResponse& r) { return r.curves.total_power; })
      .def_property_readonly("n_components", [](const PyResponse& r) { return r.curves.n_components; })
      .def("__repr__",
           [](const PyResponse& r) {
             std::string peaks;
             for (std::size_t k = 0; k < r.curves.outputs.size() && k < 4; ++k)
               peaks += (k ? "; " : "") + r.curves.outputs[k].label + " peak " + io::format("%.4g", r.curves.peak[k]) + " " +
                        r.curves.outputs[k].unit + " at " + io::format("%.2f", r.x_hz(r.curves.peak_at[k])) + " Hz";
             if (r.curves.outputs.size() > 4) peaks += "; ...";
             return "<gearvib.Response " + std::to_string(r.x_hz.size()) + " points " + io::format("%g", r.x_hz(0)) + "-" +
                    io::format("%g", r.x_hz(r.x_hz.size() - 1)) + " Hz (" + r.axis + "): " + peaks + ">";
           })
      .def_property_readonly(
          "not_reached",
          [](const PyResponse& r) { return mesh_mode_list(r.curves.outside); },
          "the modes holding >= 5 % of their strain energy in the meshes that the x range does not reach: "
          "[{mode (rigid-body modes counted, 1-based), hz, mesh_share}]")
      .def_property_readonly("frequencies_hz", [](const PyResponse& r) -> const Eigen::VectorXd& { return r.curves.modes.frequencies_hz; },
                             py::return_value_policy::reference_internal);

  m.def(
      "response",
      [](const PyScene& s, double from_hz, std::optional<double> to_hz, int points, double step_hz, const std::string& axis,
         const std::string& method, std::optional<int> n_modes, std::vector<std::string> outputs, std::optional<int> excite,
         std::vector<int> harmonics, bool unit_error, std::optional<double> damping) {
        const lumped::Scene& scene = checked(s);
        auto r = std::make_unique<PyResponse>();
        r->axis = one_of("axis", axis, {"mesh", "excitation"});
        one_of("method", method, {"modal", "direct"});
        at_least_one("modes", n_modes, "the lowest N modes, rigid-body modes counted; omit it for all");
        at_least_one("excite", excite, "a mesh number, 1-based; omit it for all meshes");
        r->damping = damping ? *damping : scene.modal_ratio.value_or(-1.0);
        if (!(r->damping >= 0.0 && r->damping < 1.0))
          throw io::InputError(s.path + ": damping: a forced response needs [damping] modal_ratio in the scene or damping= in [0, 1)");
        lumped::ResponseRequest request;
        request.axis = axis == "excitation" ? lumped::Axis::excitation : lumped::Axis::mesh_frequency;
        request.excite = excite.value_or(0) - 1;
        request.harmonics = std::move(harmonics);
        request.unit_error = unit_error;
        request.outputs = std::move(outputs);
        request.options.method = method == "direct" ? lumped::ResponseMethod::direct : lumped::ResponseMethod::modal;
        request.options.n_modes = n_modes.value_or(-1);
        request.options.damping_ratio = r->damping;
        try {
          py::gil_scoped_release release;
          // to_hz omitted: 5000 Hz, or 20 % past the highest mode that holds mesh strain energy
          r->x_hz = lumped::frequency_grid(from_hz, to_hz ? *to_hz : lumped::response_reach(scene, request, 5000.0), points, step_hz,
                                           {"from_hz", "to_hz", "points"});
          request.x_hz = r->x_hz;
          r->curves = lumped::response_curves(scene, request);
        } catch (const io::InputError& e) {
          static const std::map<std::string, std::string> keyword_of{
              {"ResponseRequest::excite", "excite"}, {"ResponseRequest::outputs", "outputs"},
              {"ResponseRequest::unit_error", "unit_error"}, {"ResponseOptions::damping_ratio", "damping"},
              {"ResponseOptions::n_modes", "modes"}};
          throw io::InputError(s.path + ": " + io::with_flag(e, keyword_of));
        }
        const lumped::ModalResult& modes = r->curves.modes;
        return modal_status_checked(py::cast(std::move(r)), modes, s.path);
      },
      py::arg("scene"), py::kw_only(), py::arg("from_hz") = 10.0, py::arg("to_hz") = py::none(), py::arg("points") = 1000,
      py::arg("step_hz") = 0.0, py::arg("axis") = "mesh", py::arg("method") = "modal", py::arg("modes") = py::none(),
      py::arg("outputs") = std::vector<std::string>{}, py::arg("excite") = py::none(), py::arg("harmonics") = std::vector<int>{},
      py::arg("unit_error") = false, py::arg("damping") = py::none(),
      "response(scene, from_hz=10, to_hz=None, ...) -> Response: the forced response to transmission error, as `gearvib "
      "response` (the keywords are its flags; to_hz=None reaches every mode holding mesh strain energy).");

  py::class_<lumped::SweepResult>(m, "Sweep", "A 1-D or 2-D study over scene keys (gearvib sweep)")
      .def_readonly("columns", &lumped::SweepResult::columns)
      .def_property_readonly("table", [](const lumped::SweepResult& r) -> const Eigen::MatrixXd& { return r.table; },
                             py::return_value_policy::reference_internal, "one row per point, columns as `columns`")
      .def_readonly("n_failed", &lumped::SweepResult::n_failed)
      .def_readonly("first_failure", &lumped::SweepResult::first_failure)
      .def_readonly("wall_seconds", &lumped::SweepResult::wall_seconds)
      .def_property_readonly(
          "not_reached",
          [](const lumped::SweepResult& r) { return mesh_mode_list(r.not_reached); },
          "with response measures: the modes of the scene as given that hold >= 5 % mesh strain energy and that the band "
          "does not reach: [{mode, hz, mesh_share}]")
      .def_readonly("kernel", &lumped::SweepResult::kernel,
                    "the instruction set the response kernel ran on: x86-64, avx2+fma or avx512 (chosen for this CPU)")
      .def_readonly("modal_updates", &lumped::SweepResult::modal_updates,
                    "points whose modes came by rank-one updates (the others were solved densely)")
      .def_readonly("rigid_body_modes", &lumped::SweepResult::n_rigid,
                    "rigid-body modes of the scene as given: column f<k>_hz is flexible mode k, mode rigid_body_modes + k")
      .def_property_readonly("timing", [](const lumped::SweepResult& r) {
        return std::map<std::string, double>{{"model", r.timing.model}, {"eigen", r.timing.eigen},
                                             {"response", r.timing.response}, {"reduction", r.timing.reduction}};
      })
      .def("__repr__", [](const lumped::SweepResult& r) {
        std::string columns;
        for (std::size_t c = 0; c < r.columns.size() && c < 6; ++c) columns += (c ? ", " : "") + r.columns[c];
        if (r.columns.size() > 6) columns += ", ...";
        return "<gearvib.Sweep " + std::to_string(r.table.rows()) + " points [" + columns + "], " + std::to_string(r.n_failed) +
               " failed, " + io::format("%.2f", r.wall_seconds) + " s>";
      });

  m.def(
      "sweep",
      [](const PyScene& s, const py::object& sets, std::vector<std::string> measures, std::pair<double, double> band,
         double band_step, const std::string& axis, std::optional<int> excite, std::vector<int> harmonics, bool unit_error,
         std::optional<double> damping, std::optional<int> frequencies, std::optional<int> threads, bool dense_modes,
         const py::object& progress) {
        const lumped::Scene& scene = checked(s);
        lumped::SweepOptions o;
        o.rank_one_updates = !dense_modes;
        const std::string sets_rule = "sets: must be {PATH: VALUES} or [(PATH, VALUES), ...], VALUES 'FROM:TO:STEP' or numbers";
        if (py::isinstance<py::str>(sets) || !(py::isinstance<py::dict>(sets) || py::isinstance<py::sequence>(sets)))
          throw io::InputError(sets_rule);
        const py::object items = py::isinstance<py::dict>(sets) ? sets.attr("items")() : sets;
        for (const py::handle item : items) {
          if (!py::isinstance<py::sequence>(item) || py::isinstance<py::str>(item) || py::len(item) != 2 ||
              !py::isinstance<py::str>(item.cast<py::sequence>()[0]))
            throw io::InputError(sets_rule);
          const auto pair = item.cast<py::sequence>();
          const auto path = pair[0].cast<std::string>();
          o.parameters.push_back({path, sweep_values(path, pair[1])});
        }
        o.measures = std::move(measures);
        o.band_from = band.first;
        o.band_to = band.second;
        o.band_step = band_step;
        o.axis = one_of("axis", axis, {"mesh", "excitation"}) == "mesh" ? lumped::Axis::mesh_frequency : lumped::Axis::excitation;
        o.excite = at_least_one("excite", excite, "a mesh number, 1-based; omit it for all meshes").value_or(0) - 1;
        o.harmonics = std::move(harmonics);
        o.unit_error = unit_error;
        o.damping = damping;
        o.n_frequencies = at_least_one("frequencies", frequencies, "the lowest N flexible modes; omit it for all").value_or(0);
        o.threads = at_least_one("threads", threads, "worker threads; omit it for all cores").value_or(0);
        const auto report = gil_callback<long, long>(progress);
        lumped::SweepResult r;
        try {
          py::gil_scoped_release release;
          r = lumped::sweep(scene, o, report);
        } catch (const io::InputError& e) {
          static const std::map<std::string, std::string> keyword_of{{"SweepOptions::parameters", "sets"},
                                                                     {"SweepOptions::measures", "measures"},
                                                                     {"SweepOptions::damping", "damping"},
                                                                     {"SweepOptions::unit_error", "unit_error"}};
          throw io::InputError(s.path + ": " + io::with_flag(e, keyword_of));
        } catch (const std::invalid_argument& e) {
          throw io::InputError(s.path + ": " + e.what());
        }
        if (r.n_failed > 0) {
          const std::string line = s.path + ": " + std::to_string(r.n_failed) + " of " + std::to_string(r.table.rows()) +
                                   " sweep points failed (their rows hold NaN); first: " + r.first_failure;
          if (PyErr_WarnEx(PyExc_RuntimeWarning, line.c_str(), 1) < 0) throw py::error_already_set();
        }
        return r;
      },
      py::arg("scene"), py::arg("sets"), py::arg("measures"), py::kw_only(), py::arg("band") = std::pair<double, double>{1000.0, 3000.0},
      py::arg("band_step") = 2.0, py::arg("axis") = "excitation", py::arg("excite") = py::none(),
      py::arg("harmonics") = std::vector<int>{}, py::arg("unit_error") = false, py::arg("damping") = py::none(),
      py::arg("frequencies") = py::none(), py::arg("threads") = py::none(), py::arg("dense_modes") = false,
      py::arg("progress") = py::none(),
      "sweep(scene, sets, measures, ...) -> Sweep: a 1-D or 2-D study over scene keys, as `gearvib sweep` (sets is "
      "{path: 'FROM:TO:STEP'} or [(path, values)]; the keywords are its flags). progress(done, total) is called about 10 "
      "times a second. Failed points warn and leave NaN rows.");
}
