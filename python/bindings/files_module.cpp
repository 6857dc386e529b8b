// _impulse_files: the Python bindings of impulse's file formats alone
// (docs/python.md): datasets, trajectories and the weights check. It links
// impulse::io and nothing that meshes (no Gmsh, no assimp: the link rule of
// the top CMakeLists.txt), so that a tool that only reads impulse's files
// (the report generator, data loading) does not load the simulator. _impulse
// re-exports these functions and errors, so both spellings work.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "io/dataset_file.hpp"
#include "io/output_error.hpp"
#include "io/trajectory_file.hpp"
#include "io/weights_file.hpp"

namespace py = pybind11;
using namespace impulse;

namespace {

using RowMatrixI = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

py::dict trajectory_dict(const DatasetTrajectory& t) {
  py::dict d;
  d["index"] = t.index;
  d["seed"] = t.seed;
  d["sample"] = t.sample.dump();
  d["body"] = t.shell ? "shell" : "solid";
  d["rest_positions"] = t.rest;
  d["masses"] = t.masses;
  d["tets"] = RowMatrixI(t.tets.cast<int>());
  d["triangles"] = RowMatrixI(t.triangles.cast<int>());
  d["youngs_modulus"] = t.youngs_modulus;
  d["poisson_ratio"] = t.poisson_ratio;
  d["density"] = t.density;
  d["thickness"] = t.thickness;
  d["pins"] = t.pins;
  d["external_acceleration"] = Eigen::Vector3d(t.gravity);
  if (t.ground) {
    py::dict g;
    g["friction"] = t.ground->friction;
    g["stiffness"] = t.ground->stiffness;
    g["thickness"] = t.ground->thickness;
    d["ground"] = g;
  } else {
    d["ground"] = py::none();
  }
  d["dt"] = t.dt;
  d["times"] = t.times;
  d["x"] = t.x;
  d["v"] = t.v;
  return d;
}

template <class List>
List elements(const RowMatrixI& m, const char* name) {
  if (m.rows() > 0 && m.cols() != List::ColsAtCompileTime)
    throw std::invalid_argument(std::string(name) + " must have " + std::to_string(List::ColsAtCompileTime) +
                                " columns, got " + std::to_string(m.cols()));
  List out(m.rows(), List::ColsAtCompileTime);
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (int c = 0; c < List::ColsAtCompileTime; ++c) out(r, c) = m(r, c);
  return out;
}

/// The inverse of trajectory_dict (read_dataset's records), checked by the reader on the way back.
DatasetTrajectory trajectory_from_dict(const py::dict& d) {
  DatasetTrajectory t;
  t.index = d["index"].cast<int>();
  t.shell = d["body"].cast<std::string>() == "shell";
  t.rest = d["rest_positions"].cast<Positions>();
  t.masses = d["masses"].cast<Eigen::VectorXd>();
  t.seed = d.contains("seed") ? d["seed"].cast<unsigned long long>() : 0;
  t.tets = elements<TetList>(d["tets"].cast<RowMatrixI>(), "tets");
  t.triangles = elements<TriList>(d["triangles"].cast<RowMatrixI>(), "triangles");
  t.youngs_modulus = d["youngs_modulus"].cast<double>();
  t.poisson_ratio = d["poisson_ratio"].cast<double>();
  t.density = d["density"].cast<double>();
  t.thickness = d["thickness"].cast<double>();
  t.pins = d["pins"].cast<std::vector<int>>();
  t.gravity = d["external_acceleration"].cast<Eigen::Vector3d>();
  if (d.contains("ground") && !d["ground"].is_none()) {
    const py::dict g = d["ground"].cast<py::dict>();
    t.ground = DatasetGround{g["friction"].cast<double>(), g["stiffness"].cast<double>(),
                             g["thickness"].cast<double>()};
  }
  t.dt = d["dt"].cast<double>();
  t.times = d["times"].cast<std::vector<double>>();
  t.x = d["x"].cast<std::vector<Positions>>();
  t.v = d["v"].cast<std::vector<Positions>>();
  t.sample = d.contains("sample") ? nlohmann::json::parse(d["sample"].cast<std::string>()) : nlohmann::json::object();
  return t;
}

}  // namespace

PYBIND11_MODULE(_impulse_files, m) {
  m.doc() = "impulse's file formats: datasets, trajectories, weights (no simulator)";
  py::register_exception<WeightsError>(m, "WeightsError", PyExc_ValueError);
  py::register_exception<DatasetError>(m, "DatasetError", PyExc_ValueError);
  py::register_exception<TrajectoryError>(m, "TrajectoryError", PyExc_RuntimeError);
  py::register_exception<OutputError>(m, "OutputError", PyExc_OSError);

  m.def("read_dataset", [](const std::string& path) {
    const Dataset d = read_dataset(path);
    py::dict out;
    out["kind"] = d.header.kind;
    out["config"] = d.header.config;
    out["seed"] = d.header.seed;
    py::list ts;
    for (const auto& t : d.trajectories) ts.append(trajectory_dict(t));
    out["trajectories"] = ts;
    return out;
  });
  m.def(
      "write_dataset",
      [](const std::string& path, const py::dict& dataset) {
        // Each trajectory as a part file, then the assembler (as `impulse dataset` does).
        const std::filesystem::path parts = path + ".parts";
        std::filesystem::create_directories(parts);
        std::vector<std::filesystem::path> files;
        for (const auto& item : dataset["trajectories"].cast<py::list>()) {
          const DatasetTrajectory t = trajectory_from_dict(item.cast<py::dict>());
          files.push_back(parts / (std::to_string(t.index) + ".h5"));
          write_trajectory_part(files.back(), t);
        }
        const DatasetHeader header{dataset["kind"].cast<std::string>(), "impulse python bindings",
                                   dataset["config"].cast<std::string>(), dataset["seed"].cast<unsigned long>(),
                                   int(files.size()), ""};
        assemble_dataset(path, header, files);
        std::filesystem::remove_all(parts);
      },
      py::arg("path"), py::arg("dataset"),
      "Write a dataset file from a dict shaped like read_dataset's (kind, config, seed, trajectories)");
  m.def("read_trajectory", [](const std::string& path) {
    const Trajectory t = read_trajectory(path);
    py::dict d;
    d["attributes"] = t.attributes;
    d["rest_positions"] = t.rest_positions;
    d["masses"] = t.masses;
    d["times"] = t.times;
    d["steps"] = t.steps;
    d["positions"] = t.positions;
    d["velocities"] = t.velocities;
    d["diagnostics"] = t.diagnostics;
    return d;
  });
  m.def("validate_weights", [](const std::string& path) { read_weights(path); },
        "Read a weights file with the C++ loader (raises WeightsError saying what differs)");
}
