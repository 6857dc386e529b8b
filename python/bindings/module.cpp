// _impulse: Python bindings of impulse (docs/python.md). Physics has one
// implementation: the trainer evaluates the eq. 9 potential and its gradient
// here, on the same C++ energies the reference stepper uses. The file formats
// are bound in _impulse_files (files_module.cpp) and re-exported here.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "neural/contact_impulse_spread.hpp"
#include "neural/mesh_graph.hpp"
#include "neural/network_line_search.hpp"
#include "eval/step_problem.hpp"
#include "datagen/dataset_generator.hpp"
#include "io/dataset_file.hpp"
#include "io/json_reader.hpp"
#include "io/output_error.hpp"
#include "scenes/scene_builder.hpp"
#include "scenes/stepper_factory.hpp"
#include "sim/warnings.hpp"
#include "io/trajectory_file.hpp"
#include "io/weights_file.hpp"
#include "sim/diagnostics.hpp"
#include "sim/momentum_step.hpp"

namespace py = pybind11;
using namespace impulse;

namespace {

using RowMatrixI = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct PyScene {
  std::shared_ptr<BuiltScene> scene;
  std::shared_ptr<const Model> model;  // aliasing scene->model
};

PyScene load(const std::string& path) {
  auto s = std::make_shared<BuiltScene>(load_scene(path));
  return {s, std::shared_ptr<const Model>(s, &s->model)};
}

py::dict graph_dict(const MeshGraph& g) {
  RowMatrixI edges(g.edges.size(), 2), hinges(g.hinges.size(), 4);
  for (size_t e = 0; e < g.edges.size(); ++e) edges.row(e) << g.edges[e][0], g.edges[e][1];
  for (size_t h = 0; h < g.hinges.size(); ++h)
    hinges.row(h) << g.hinges[h][0], g.hinges[h][1], g.hinges[h][2], g.hinges[h][3];
  py::dict d;
  d["edges"] = edges;
  d["rest_length"] = g.rest_length;
  d["hinges"] = hinges;
  d["hinge_edge"] = g.hinge_edge;
  d["edge_hinge"] = g.edge_hinge;
  d["rest_angle"] = g.rest_angle;
  d["mean_rest_length"] = g.mean_rest_length;
  RowMatrixI tets(g.tets.size(), 4), edge_tet(g.edge_tet.size(), 2);  // (edge, tet) pairs
  for (size_t t = 0; t < g.tets.size(); ++t) tets.row(t) << g.tets[t][0], g.tets[t][1], g.tets[t][2], g.tets[t][3];
  for (size_t e = 0; e + 1 < g.edge_tet_offset.size(); ++e)
    for (int k = g.edge_tet_offset[e]; k < g.edge_tet_offset[e + 1]; ++k) edge_tet.row(k) << int(e), g.edge_tet[k];
  d["tets"] = tets;
  d["tet_rest_volume"] = g.tet_rest_volume;
  d["edge_tet"] = edge_tet;
  return d;
}

py::dict model_dict(const Model& m) {
  py::dict d;
  d["vertex_count"] = m.vertex_count();
  d["dt"] = m.dt();
  d["gravity"] = Eigen::Vector3d(m.gravity());
  d["masses"] = m.masses();
  d["rest_positions"] = m.rest_positions();
  py::list bodies;
  for (const Body& b : m.bodies()) {
    py::dict bd;
    bd["name"] = b.name;
    bd["kind"] = b.kind == BodyKind::Solid ? "solid" : "shell";
    bd["first_vertex"] = b.first_vertex;
    bd["vertex_count"] = b.vertex_count;
    const bool shell = b.kind == BodyKind::Shell;
    bd["youngs_modulus"] = shell ? b.shell.youngs_modulus : b.solid.youngs_modulus;
    bd["poisson_ratio"] = shell ? b.shell.poisson_ratio : b.solid.poisson_ratio;
    bd["density"] = shell ? b.shell.density : b.solid.density;
    bd["thickness"] = shell ? b.shell.thickness : 1.0;
    bd["tets"] = RowMatrixI(b.tets.cast<int>());
    bd["triangles"] = RowMatrixI(b.triangles.cast<int>());
    bodies.append(bd);
  }
  d["bodies"] = bodies;
  return d;
}

State make_state(double t, const Positions& x, const Positions& v) { return State{t, x, v}; }

/// A (B, V, 3) float64 array's sample b as a (V, 3) matrix.
Positions sample_of(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, py::ssize_t b) {
  return Eigen::Map<const Positions>(a.data(b, 0, 0), a.shape(1), 3);
}

void require_batch(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, const char* name,
                   py::ssize_t batch, py::ssize_t vertices) {
  if (a.ndim() != 3 || a.shape(0) != batch || a.shape(1) != vertices || a.shape(2) != 3)
    throw std::invalid_argument(std::string(name) + " must be (" + std::to_string(batch) + ", " +
                                std::to_string(vertices) + ", 3), one (V, 3) array per sample");
}

/// The file bindings live in _impulse_files (python/bindings/files_module.cpp,
/// which loads without the simulator); _impulse offers them under the same
/// names, and the file errors its own C++ code throws (weights read by a
/// stepper, a trajectory written) raise the same Python types.
void reexport_file_bindings(py::module_& m) {
  py::module_ files = py::module_::import("_impulse_files");
  for (const char* name : {"read_dataset", "write_dataset", "read_trajectory", "validate_weights", "WeightsError",
                           "DatasetError", "TrajectoryError", "OutputError"})
    m.attr(name) = files.attr(name);
  static PyObject* weights_error = py::object(files.attr("WeightsError")).release().ptr();
  static PyObject* dataset_error = py::object(files.attr("DatasetError")).release().ptr();
  static PyObject* trajectory_error = py::object(files.attr("TrajectoryError")).release().ptr();
  static PyObject* output_error = py::object(files.attr("OutputError")).release().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const WeightsError& e) {
      PyErr_SetString(weights_error, e.what());
    } catch (const DatasetError& e) {
      PyErr_SetString(dataset_error, e.what());
    } catch (const TrajectoryError& e) {
      PyErr_SetString(trajectory_error, e.what());
    } catch (const OutputError& e) {
      PyErr_SetString(output_error, e.what());
    }
  });
}

}  // namespace

PYBIND11_MODULE(_impulse, m) {
  m.doc() = "impulse: deformable-body simulation with implicit-Euler and neural steppers";
  set_warning_sink(stderr_warning_sink());  // the library's warnings (sim/warnings.hpp), as the program prints them

  py::register_exception<SceneError>(m, "SceneError", PyExc_ValueError);
  py::register_exception<SimulationError>(m, "SimulationError", PyExc_RuntimeError);
  reexport_file_bindings(m);

  py::class_<PyScene>(m, "Scene", "A scene file built into a model and an initial state")
      .def_property_readonly("model", [](const PyScene& s) { return model_dict(*s.model); })
      .def_property_readonly("x0", [](const PyScene& s) { return s.scene->initial.x; })
      .def_property_readonly("v0", [](const PyScene& s) { return s.scene->initial.v; })
      .def_property_readonly("steps", [](const PyScene& s) { return s.scene->spec.steps; })
      .def_property_readonly("name", [](const PyScene& s) { return s.scene->spec.name; });
  m.def("load_scene", &load, py::arg("path"), "Parse, validate and build a scene file");

  py::class_<Stepper>(m, "Stepper")
      .def_property_readonly("name", &Stepper::name)
      .def(
          "step",
          [](Stepper& st, const PyScene& s, double t, const Positions& x, const Positions& v) {
            State next;
            st.step(*s.model, make_state(t, x, v), &next);
            return py::make_tuple(next.t, next.x, next.v);
          },
          py::arg("scene"), py::arg("t"), py::arg("x"), py::arg("v"),
          "One step: returns (t, x, v) after it")
      .def_property_readonly("last_stats", [](const Stepper& st) {
        const StepStats& s = st.last_stats();
        py::dict d;
        d["iterations"] = s.iterations;
        d["residual"] = s.residual;
        d["converged"] = s.converged;
        d["stop_reason"] = stop_reason_name(s.stop_reason);
        d["ms"] = s.total_ms;
        d["assembly_ms"] = s.assembly_ms;
        d["factorization_ms"] = s.factorization_ms;
        d["solve_ms"] = s.solve_ms;
        d["line_search_ms"] = s.line_search_ms;
        py::list trace;
        for (const NewtonIteration& it : s.newton_trace) {
          py::dict row;
          row["step_inf"] = it.step_inf;
          row["gradient_inf"] = it.gradient_inf;
          row["alpha"] = it.alpha;
          row["decrease"] = it.decrease;
          row["exact"] = it.exact;
          row["shift"] = it.shift;
          row["halvings"] = it.halvings;
          row["factorizations"] = it.factorizations;
          row["chord_steps"] = it.chord_steps;
          trace.append(row);
        }
        d["newton_trace"] = trace;
        const NeuralPhaseTimes& n = s.neural;
        py::dict phases;
        phases["momentum_step_ms"] = n.momentum_step_ms;
        phases["features_ms"] = n.features_ms;
        phases["matmul_ms"] = n.matmul_ms;
        phases["pointwise_ms"] = n.pointwise_ms;
        phases["gather_scatter_ms"] = n.gather_scatter_ms;
        phases["impulse_ms"] = n.impulse_ms;
        phases["contact_ms"] = n.contact_ms;
        phases["refine_ms"] = n.refine_ms;
        phases["line_search_ms"] = n.line_search_ms;
        phases["projection_ms"] = n.projection_ms;
        phases["layer_ms"] = n.layer_ms;
        d["neural_phases"] = phases;
        return d;
      });
  m.def(
      "make_stepper",
      [](const std::string& name, const std::string& options_json) {
        return make_stepper(name, nlohmann::json::parse(options_json), "options");
      },
      py::arg("name"), py::arg("options_json") = "{}",
      "Create a stepper by name ('ie', 'momentum-gnn', 'mgn', 'mgn-vp') with JSON options");
  m.def("stepper_names", &stepper_names);

  py::class_<StepProblem, std::shared_ptr<StepProblem>>(m, "StepProblem",
                                                        "The eq. 9 step problem of a model")
      .def_static("from_scene", [](const PyScene& s) { return std::make_shared<StepProblem>(s.model); })
      .def_static(
          "from_dataset",
          [](const std::string& path, int index) {
            const Dataset d = read_dataset(path);
            for (const auto& t : d.trajectories)
              if (t.index == index) return std::make_shared<StepProblem>(std::make_shared<const Model>(model_of(t)));
            throw DatasetError(path + ": no trajectory with index " + std::to_string(index));
          },
          py::arg("path"), py::arg("index"))
      .def_static(
          "all_from_dataset",
          [](const std::string& path) {
            // One read of the file for all its trajectories (from_dataset reads it per call).
            std::vector<std::shared_ptr<StepProblem>> problems;
            for (const auto& t : read_dataset(path).trajectories)
              problems.push_back(std::make_shared<StepProblem>(std::make_shared<const Model>(model_of(t))));
            return problems;
          },
          py::arg("path"), "The step problem of every trajectory of a dataset, in the file's order")
      .def_property_readonly("model", [](const StepProblem& p) { return model_dict(p.model()); })
      .def_property_readonly("graph", [](const StepProblem& p) { return graph_dict(build_mesh_graph(p.model())); })
      .def("pinned_mask",
           [](const StepProblem& p, double t_end) {
             const auto m = p.pinned_mask(t_end);
             return std::vector<bool>(m.begin(), m.end());
           })
      .def(
          "momentum_step",
          [](const StepProblem& p, double t, const Positions& x, const Positions& v, bool contact) {
            return contact ? p.momentum_step(make_state(t, x, v))
                           : impulse::momentum_step(p.model(), make_state(t, x, v), nullptr);
          },
          py::arg("t"), py::arg("x"), py::arg("v"), py::arg("contact") = true,
          "x + dt v + dt^2 g with pins at t + dt, and contact per vertex unless contact=False")
      .def_property_readonly("has_contact", &StepProblem::has_contact)
      .def(
          "contact_after_network",
          [](const StepProblem& p, double t, const Positions& x, const Positions& v, const Positions& y) {
            return p.contact_after_network(make_state(t, x, v), y);
          },
          py::arg("t"), py::arg("x"), py::arg("v"), py::arg("predicted"),
          "The neural steppers' second contact solve (penalty only) on a network's prediction")
      .def(
          "potential",
          [](StepProblem& p, double t, const Positions& x, const Positions& v, const Positions& y) {
            return p.potential(make_state(t, x, v), y);
          },
          py::arg("t"), py::arg("x"), py::arg("v"), py::arg("candidate"),
          "Phi(candidate) for the step from (t, x, v)")
      .def(
          "potential_and_gradient",
          [](StepProblem& p, double t, const Positions& x, const Positions& v, const Positions& y) {
            Eigen::VectorXd g;
            const double value = p.potential_and_gradient(make_state(t, x, v), y, &g);
            return py::make_tuple(value, Positions(Eigen::Map<const Positions>(g.data(), y.rows(), 3)));
          },
          py::arg("t"), py::arg("x"), py::arg("v"), py::arg("candidate"),
          "Phi(candidate) and dPhi/dx (zero on pinned vertices)")
      .def(
          "potential_and_gradient_batch",
          [](StepProblem& p, const std::vector<double>& t,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& x,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& v,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& y) {
            const py::ssize_t B = py::ssize_t(t.size()), V = p.model().vertex_count();
            require_batch(x, "x", B, V);
            require_batch(v, "v", B, V);
            require_batch(y, "candidates", B, V);
            Eigen::VectorXd values(B);
            py::array_t<double> gradients({B, V, py::ssize_t(3)});
            Eigen::VectorXd g;
            for (py::ssize_t b = 0; b < B; ++b) {
              values[b] = p.potential_and_gradient(make_state(t[b], sample_of(x, b), sample_of(v, b)), sample_of(y, b), &g);
              std::copy(g.data(), g.data() + g.size(), gradients.mutable_data(b, 0, 0));
            }
            return py::make_tuple(values, gradients);
          },
          py::arg("t"), py::arg("x"), py::arg("v"), py::arg("candidates"),
          "Phi and dPhi/dx for B samples of this problem at once: t (B,), x, v, candidates (B, V, 3); "
          "each sample's momentum step comes from its start state (t, x, v). Returns (values (B,), gradients (B, V, 3))")
      .def(
          "solve",
          [](StepProblem& p, double t, const Positions& x, const Positions& v, double tol) {
            const State n = p.solve(make_state(t, x, v), tol, nullptr);
            return py::make_tuple(n.t, n.x, n.v);
          },
          py::arg("t"), py::arg("x"), py::arg("v"), py::arg("tolerance") = 1e-8,
          "The implicit-Euler step (reference)");

  py::class_<ContactImpulseSpread>(m, "ContactImpulseSpread",
                                   "A contact displacement shared over each contact vertex's k-ring in "
                                   "proportion to mass, as the neural steppers' contact_spread_rings does")
      .def(py::init([](const StepProblem& p, int rings) {  // rings < 1: ValueError from the constructor
             return ContactImpulseSpread(build_mesh_graph(p.model()), p.model().masses(), rings);
           }),
           py::arg("problem"), py::arg("rings"))
      .def("ring", &ContactImpulseSpread::ring, py::arg("vertex"), "The closed k-ring of a vertex (it first)")
      .def(
          "spread",
          [](const ContactImpulseSpread& c, const Positions& d, const std::vector<bool>& pinned) {
            if (size_t(d.rows()) != pinned.size()) throw py::value_error("one pinned flag per vertex expected");
            return c.spread(d, std::vector<char>(pinned.begin(), pinned.end()));
          },
          py::arg("displacement"), py::arg("pinned"),
          "delta_j = sum_b m_b d_b / M_b over the rings holding j (pinned: StepProblem.pinned_mask(t + dt))");

  py::class_<NetworkLineSearch>(m, "NetworkLineSearch",
                                "The neural steppers' line search along a network's step (line_search): "
                                "the lowest eq. 9 potential without contact on the ray from x_m through "
                                "the prediction")
      .def(py::init([](const StepProblem& p, double slope_tolerance, int max_evaluations) {
             return std::make_unique<NetworkLineSearch>(p.model(), slope_tolerance, max_evaluations);
           }),
           py::arg("problem"), py::arg("slope_tolerance") = NetworkLineSearch::kSlopeTolerance,
           py::arg("max_evaluations") = NetworkLineSearch::kMaxEvaluations, py::keep_alive<1, 2>())
      .def_readonly_static("SLOPE_TOLERANCE", &NetworkLineSearch::kSlopeTolerance)
      .def(
          "search",
          [](NetworkLineSearch& s, const Positions& x_m, Positions x) {
            if (x.rows() != s.vertex_count() || x_m.rows() != x.rows())
              throw py::value_error("x_m and the prediction need one row per vertex");
            const LineSearchOutcome o = s.search(x_m, &x);
            return py::make_tuple(x, o.alpha, o.evaluations);
          },
          py::arg("x_m"), py::arg("predicted"),
          "(the point returned (V, 3), alpha, potential and gradient evaluations) from x_m through the "
          "prediction (pinned vertices equal in both)");

  m.def(
      "write_trajectory",
      [](const std::string& path, const PyScene& s, const std::vector<double>& times,
         const std::vector<Positions>& positions, const std::vector<Positions>& velocities,
         const std::string& stepper, const std::string& stepper_options) {
        if (times.size() != positions.size() || times.size() != velocities.size())
          throw std::invalid_argument("times, positions and velocities need one entry per frame");
        TrajectoryMetadata meta{s.scene->spec.source.dump(), s.scene->spec.file.string(), stepper, stepper_options,
                                s.model->dt()};
        TrajectoryWriter w(path, *s.model, meta, {});
        for (size_t k = 0; k < times.size(); ++k) w.append_frame(long(k), State{times[k], positions[k], velocities[k]});
        w.close();
      },
      py::arg("path"), py::arg("scene"), py::arg("times"), py::arg("positions"), py::arg("velocities"),
      py::arg("stepper") = "", py::arg("stepper_options") = "{}",
      "Write frames (for example a PyTorch rollout) as a trajectory file of the scene, frame k at step k");
  m.def(
      "write_random_weights",
      [](const std::string& path, const std::string& model, const std::string& body, int latent,
         int layers, unsigned seed, double scale, bool volume_ratio, bool volume_factor) {
        write_weights(path, random_weights(model == "mgn" ? NetworkKind::MeshGraphNet : NetworkKind::MomentumGnn,
                                           body == "shell" ? NetworkBody::Shell : NetworkBody::Solid, latent,
                                           layers, seed, scale, volume_ratio, volume_factor));
      },
      py::arg("path"), py::arg("model"), py::arg("body"), py::arg("latent"), py::arg("layers"),
      py::arg("seed") = 0, py::arg("scale") = 1.0, py::arg("volume_ratio") = false,
      py::arg("volume_factor") = false);
}
