// gearvib._fem: the 3-D FE model (deal.II) and compare for Python, imported on the first FE call
// so that the lumped functions never load deal.II or Gmsh. The runs release the GIL; progress
// lines reach a Python callable.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <deal.II/base/exceptions.h>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "common.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/fem/write_fem.hpp"
#include "gearvib/lumped/scene.hpp"
#include "gearvib/studies/compare_report.hpp"
#include "gearvib/studies/update_report.hpp"
#include "gearvib/studies/comparison.hpp"

namespace gearvib::python {
namespace {

py::handle solve_error_type;

/// An FE run as `gearvib fem` makes it.
struct PyFem {
  std::string title, source, mesh_name;
  fem::Solution solution;
  io::FemReport report() const { return {title, source, mesh_name, &solution}; }
};

/// The keyword each options field is set by, for the library's messages.
const std::map<std::string, std::string>& keyword_of() {
  static const std::map<std::string, std::string> names{
      {"FemOverrides::modes", "modes"},         {"FemOverrides::order", "order"},
      {"FemOverrides::element_size", "element_size"}, {"FemOverrides::shaft_ends", "shaft_ends"},
      {"FemOverrides::coupling", "coupling"},   {"FemOverrides::geometry", "geometry"},
      {"FemOverrides::corner_refinement", "corner_refinement"},
      {"SolveOptions::shift", "shift"},         {"SolveOptions::block_size", "block_size"},
      {"SolveOptions::modes", "modes"},         {"CorrelationOptions::mac_floor", "mac_floor"},
      {"CorrelationOptions::tolerance", "tolerance"}, {"CorrelationOptions::band_max_hz", "band"},
      {"CorrelationOptions::band_min_hz", "band"},
      {"UpdateOptions::regularisation", "regularisation"}, {"UpdateOptions::min_factor", "min_factor"},
      {"UpdateOptions::max_factor", "max_factor"},   {"UpdateOptions::weights", "weights"},
      {"UpdateOptions::mac_floor", "pair_floor"},   {"UpdateOptions::deadband", "deadband"}};
  return names;
}

/// The scene with the FE keywords applied, or io::InputError naming the keyword.
lumped::Scene with_overrides(const PyScene& s, const fem::FemOverrides& o) {
  lumped::Scene scene = s.scene;
  try {
    fem::apply_fem_overrides(o, scene);
  } catch (const io::InputError& e) {
    throw io::InputError(s.path + ": " + io::with_flag(e, keyword_of()));
  }
  if (!scene.material_only)
    if (const auto issue = lumped::first_validation_issue(scene)) throw io::InputError(s.path + ": " + issue->sentence);
  return scene;
}

/// compare()'s and update()'s shared keywords as the library's options: `band` is None (every
/// lumped flexible mode), TO or (FROM, TO) in Hz, as `--band`.
studies::ComparisonOptions comparison_options(double mac_floor, double tolerance, const py::object& band,
                                              std::optional<int> modes, const py::object& progress) {
  if (modes && *modes < 1) throw io::InputError("modes = " + std::to_string(*modes) + ": must lie in 1..2000");
  studies::ComparisonOptions co;
  co.correlation.mac_floor = mac_floor;
  co.correlation.tolerance = tolerance;
  if (!band.is_none()) {
    double from = 0.0, to = 0.0;
    if (py::isinstance<py::float_>(band) || py::isinstance<py::int_>(band)) {
      to = band.cast<double>();
    } else {
      const auto pair = band.cast<std::vector<double>>();
      if (pair.size() != 2) throw io::InputError("band: expected TO or (FROM, TO) in Hz");
      from = pair[0], to = pair[1];
    }
    if (!(from >= 0.0) || !(to > from))
      throw io::InputError("band = (" + io::format_number(from) + ", " + io::format_number(to) + "): need 0 <= FROM < TO (Hz)");
    co.correlation.band_min_hz = from, co.correlation.band_max_hz = to;
  }
  co.fe_modes = modes.value_or(0);
  co.progress = gil_callback<const std::string&>(progress);
  try {
    co.validate();
  } catch (const io::InputError& e) {
    throw io::InputError(io::with_flag(e, keyword_of()), e.key_path());
  }
  return co;
}

fem::FemOverrides overrides(std::optional<std::string> mesh, std::optional<int> modes, std::optional<int> order,
                            std::optional<double> element_size, std::optional<std::string> coupling,
                            std::optional<std::string> shaft_ends, std::optional<std::string> geometry,
                            std::optional<double> corner_refinement) {
  fem::FemOverrides o;
  o.mesh = mesh.value_or("");
  if (modes && *modes < 1) throw io::InputError("modes = " + std::to_string(*modes) + ": must lie in 1..2000");
  if (element_size && !(*element_size > 0.0)) throw io::InputError("element_size = " + io::format_number(*element_size) + ": must be > 0 m");
  o.modes = modes.value_or(0);
  if (order && *order != 1 && *order != 2) throw io::InputError("order = " + std::to_string(*order) + ": must be 1 or 2");
  o.order = order.value_or(0);
  o.element_size = element_size.value_or(0.0);
  o.coupling = coupling.value_or("");
  o.shaft_ends = shaft_ends.value_or("");
  o.geometry = geometry.value_or("");
  if (corner_refinement && !(*corner_refinement > 0.0))  // 0 would mean "keep" to apply_fem_overrides
    throw io::InputError("corner_refinement = " + io::format_number(*corner_refinement) + ": must lie in (0, 1]");
  o.corner_refinement = corner_refinement.value_or(0.0);
  return o;
}

}  // namespace
}  // namespace gearvib::python

PYBIND11_MODULE(_fem, m) {
  using namespace gearvib;
  using namespace gearvib::python;
  m.doc() = "gearvib's 3-D FE model (deal.II, Gmsh) and the lumped-against-FE comparison";
  // A failed deal.II Assert (Debug builds of deal.II) throws instead of ending the interpreter.
  dealii::deal_II_exceptions::disable_abort_on_exception();

  const py::module_ lumped_module = py::module_::import("gearvib._lumped");
  translate_input_errors(lumped_module.attr("InputError"));
  solve_error_type = py::object(lumped_module.attr("SolveError")).release();

  py::class_<PyFem>(m, "Fem", "The FE model's modes (gearvib fem)")
      .def_property_readonly("frequencies_hz", [](const PyFem& r) -> const Eigen::VectorXd& { return r.solution.frequencies_hz; },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("eigenvalues", [](const PyFem& r) -> const Eigen::VectorXd& { return r.solution.eigenvalues; },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("fitted_shapes", [](const PyFem& r) -> const Eigen::MatrixXd& { return r.solution.fitted; },
                             py::return_value_policy::reference_internal,
                             "each body's fitted rigid-body motion per mode, rows as `labels`")
      .def_property_readonly("body_rigidity", [](const PyFem& r) -> const Eigen::MatrixXd& { return r.solution.body_rigidity; },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("labels", [](const PyFem& r) { return labels(r.solution.coordinates); })
      .def_property_readonly("group_names", [](const PyFem& r) { return r.solution.group_names; })
      .def_property_readonly("body_mass", [](const PyFem& r) { return r.solution.body_mass; })
      .def_property_readonly("n_rigid", [](const PyFem& r) { return r.solution.n_rigid; })
      .def_property_readonly("n_dofs", [](const PyFem& r) { return r.solution.n_dofs; })
      .def_property_readonly("mesh", [](const PyFem& r) { return r.mesh_name; })
      .def_property_readonly("status", [](const PyFem& r) { return std::string(to_string(r.solution.status)); })
      .def_property_readonly("message", [](const PyFem& r) { return r.solution.message; })
      .def("to_json", [](const PyFem& r) { return io::fem_json(r.report()); }, "the JSON of `gearvib fem --json`")
      .def(
          "write_vtu", [](const PyFem& r, const std::string& path) { io::write_vtu(r.solution, path, {r.source}); },
          py::arg("path"), "the mode shapes as VTU (ParaView), as `gearvib fem --vtu`");

  m.def(
      "fem",
      [](const PyScene& s, std::optional<std::string> mesh, std::optional<int> modes, std::optional<int> order,
         std::optional<double> element_size, std::optional<std::string> coupling, std::optional<std::string> shaft_ends,
         std::optional<std::string> geometry, std::optional<double> corner_refinement, std::optional<double> shift,
         const std::string& eigensolver, int block_size, const py::object& progress) {
        const lumped::Scene scene =
            with_overrides(s, overrides(mesh, modes, order, element_size, coupling, shaft_ends, geometry, corner_refinement));
        one_of("eigensolver", eigensolver, fem::eigensolver_names());
        if (block_size < 1 || block_size > 64) throw io::InputError("block_size = " + std::to_string(block_size) + ": must lie in 1..64");
        if (shift && !(*shift < 0.0))
          throw io::InputError("shift = " + io::format_number(*shift) + ": must be < 0 rad^2/s^2 (the shift lies below the rigid-body modes)");
        auto r = std::make_unique<PyFem>();
        r->title = scene.title;
        r->source = s.path;
        const auto say = gil_callback<const std::string&>(progress);
        {
          py::gil_scoped_release release;
          try {
            fem::SolveOptions so;
            so.modes = scene.fem.modes;
            so.shift = shift.value_or(0.0);
            so.eigensolver = fem::eigensolver_from_name(eigensolver, "eigensolver");
            so.block_size = block_size;
            so.progress = say;
            fem::SceneSolution run = fem::solve_scene(scene, s.path, so, [&](const std::string& w) { say("warning: " + w); });
            r->solution = std::move(run.solution);
            r->mesh_name = std::move(run.mesh_name);
          } catch (const io::InputError& e) {
            throw io::InputError(io::with_flag(e, keyword_of()), e.key_path());
          }
        }
        const fem::Solution& solution = r->solution;
        report_status(py::reinterpret_borrow<py::object>(solve_error_type), solution.status,
                      s.path + ": the FE modal solve failed: " + solution.message, s.path + ": " + solution.message);
        return r;
      },
      py::arg("scene"), py::kw_only(), py::arg("mesh") = py::none(), py::arg("modes") = py::none(), py::arg("order") = py::none(),
      py::arg("element_size") = py::none(), py::arg("coupling") = py::none(), py::arg("shaft_ends") = py::none(),
      py::arg("geometry") = py::none(), py::arg("corner_refinement") = py::none(), py::arg("shift") = py::none(),
      py::arg("eigensolver") = "block", py::arg("block_size") = 8,
      py::arg("progress") = py::none());

  py::class_<studies::Comparison>(m, "Comparison", "The lumped model against the FE model (gearvib compare)")
      .def_property_readonly("passed", [](const studies::Comparison& c) { return c.correlation.pass; })
      .def_property_readonly("summary", [](const studies::Comparison& c) { return c.correlation.summary; })
      .def_property_readonly("lumped_frequencies_hz", [](const studies::Comparison& c) -> const Eigen::VectorXd& { return c.lumped.frequencies_hz; },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("fe_frequencies_hz", [](const studies::Comparison& c) -> const Eigen::VectorXd& { return c.fe.frequencies_hz; },
                             py::return_value_policy::reference_internal)
      .def("to_json", [](const studies::Comparison& c) { return studies::correlation_json(c); }, "the JSON of `gearvib compare --json`")
      .def("table", [](const studies::Comparison& c) { return studies::correlation_table(c); }, "the table `gearvib compare` prints")
      .def(
          "write_report",
          [](const studies::Comparison& c, const std::string& folder) {
            std::vector<std::string> inputs{c.scene_path};
            if (c.scene.fem.mesh_file) inputs.push_back(*c.scene.fem.mesh_file);
            io::prepare_output_folder(folder, studies::compare_report_files(), inputs, "report");
            py::gil_scoped_release release;
            studies::write_compare_report(c, folder);
          },
          py::arg("folder"), "report.html, report.md, JSON, CSV and SVG into `folder`, as `gearvib compare --report`");

  m.def(
      "compare",
      [](const PyScene& s, double mac_floor, double tolerance, const py::object& band, std::optional<std::string> mesh,
         std::optional<int> modes, std::optional<int> order, std::optional<double> element_size, std::optional<std::string> coupling,
         std::optional<std::string> shaft_ends, std::optional<std::string> geometry, std::optional<double> corner_refinement,
         const py::object& progress) {
        const lumped::Scene scene = with_overrides(s, overrides(std::move(mesh), std::nullopt, order, element_size, coupling,
                                                                shaft_ends, geometry, corner_refinement));
        studies::ComparisonOptions co = comparison_options(mac_floor, tolerance, band, modes, progress);
        auto run = std::make_unique<studies::Comparison>();
        {
          py::gil_scoped_release release;
          try {
            *run = studies::compare_models(scene, s.path, co);
          } catch (const io::InputError& e) {
            throw io::InputError(io::with_flag(e, keyword_of()), e.key_path());
          }
        }
        const auto solve_error = py::reinterpret_borrow<py::object>(solve_error_type);
        report_status(solve_error, run->lumped.status, s.path + ": the modal solve failed: " + run->lumped.message,
                      s.path + ": " + run->lumped.message);
        if (run->fe.status == Status::failed) report_status(solve_error, Status::failed, s.path + ": the FE modal solve failed: " + run->fe.message, "");
        return run;
      },
      py::arg("scene"), py::kw_only(), py::arg("mac_floor") = 0.9, py::arg("tolerance") = 0.03, py::arg("band") = py::none(),
      py::arg("mesh") = py::none(), py::arg("modes") = py::none(), py::arg("order") = py::none(),
      py::arg("element_size") = py::none(), py::arg("coupling") = py::none(), py::arg("shaft_ends") = py::none(),
      py::arg("geometry") = py::none(), py::arg("corner_refinement") = py::none(), py::arg("progress") = py::none());

  py::class_<studies::UpdateRun>(m, "UpdateRun", "The lumped model's stiffnesses fitted to the FE modes (gearvib update)")
      .def_property_readonly("passed", [](const studies::UpdateRun& r) { return r.after.pass; })
      .def_property_readonly("summary", [](const studies::UpdateRun& r) { return r.after.summary; })
      .def("to_json", [](const studies::UpdateRun& r) { return studies::update_json(r, ""); }, "update.json of `gearvib update`")
      .def("table", [](const studies::UpdateRun& r) { return studies::update_table(r); }, "the lines `gearvib update` prints")
      .def(
          "write",
          [](const studies::UpdateRun& r, const std::string& folder) {
            std::vector<std::string> inputs{r.before.scene_path};
            if (r.before.scene.fem.mesh_file) inputs.push_back(*r.before.scene.fem.mesh_file);
            io::prepare_output_folder(folder, studies::update_files(), inputs, "output");
            py::gil_scoped_release release;
            return studies::write_update(r, folder, inputs);
          },
          py::arg("folder"), "updated.toml, update.json and the report into `folder`, as `gearvib update --out`; returns updated.toml's path");

  m.def(
      "update",
      [](const PyScene& s, std::vector<std::string> parameters, std::map<int, double> weights, double regularisation, double deadband, double pair_floor,
         double min_factor, double max_factor, double mac_floor, double tolerance, const py::object& band,
         std::optional<std::string> mesh, std::optional<int> modes, std::optional<int> order, std::optional<double> element_size,
         std::optional<std::string> coupling, std::optional<std::string> shaft_ends, std::optional<std::string> geometry,
         std::optional<double> corner_refinement, const std::string& from_json, const py::object& progress) {
        const lumped::Scene scene = with_overrides(s, overrides(std::move(mesh), std::nullopt, order, element_size, coupling,
                                                                shaft_ends, geometry, corner_refinement));
        studies::ComparisonOptions co = comparison_options(mac_floor, tolerance, band, modes, progress);
        studies::UpdateOptions uo;
        uo.parameters = std::move(parameters), uo.weights = std::move(weights), uo.regularisation = regularisation;
        uo.deadband = deadband;
        uo.mac_floor = pair_floor, uo.min_factor = min_factor, uo.max_factor = max_factor;
        auto run = std::make_unique<studies::UpdateRun>();
        {
          py::gil_scoped_release release;
          try {
            *run = studies::update_model(scene, s.path, co, uo, from_json);
          } catch (const io::InputError& e) {
throw io::InputError(io::with_flag(e, keyword_of()), e.key_path());
          }
        }
        const auto solve_error = py::reinterpret_borrow<py::object>(solve_error_type);
        const auto& before = run->before;
        report_status(solve_error, before.lumped.status, s.path + ": the modal solve failed: " + before.lumped.message,
                      s.path + ": " + before.lumped.message);
        if (before.fe.status == Status::failed) report_status(solve_error, Status::failed, s.path + ": the FE modal solve failed: " + before.fe.message, "");
        return run;
      },
      py::arg("scene"), py::kw_only(), py::arg("parameters") = std::vector<std::string>{}, py::arg("weights") = std::map<int, double>{},
      py::arg("regularisation") = 0.01, py::arg("deadband") = 0.01, py::arg("pair_floor") = 0.8, py::arg("min_factor") = 0.01, py::arg("max_factor") = 100.0,
      py::arg("mac_floor") = 0.9, py::arg("tolerance") = 0.03, py::arg("band") = py::none(),
      py::arg("mesh") = py::none(), py::arg("modes") = py::none(), py::arg("order") = py::none(),
      py::arg("element_size") = py::none(), py::arg("coupling") = py::none(), py::arg("shaft_ends") = py::none(),
      py::arg("geometry") = py::none(), py::arg("corner_refinement") = py::none(), py::arg("from_json") = "",
      py::arg("progress") = py::none());
}
