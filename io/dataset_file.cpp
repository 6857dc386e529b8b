#include "io/dataset_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io/hdf5_util.hpp"
#include "io/input_file.hpp"
#include "io/guarded_read.hpp"

namespace impulse {
namespace {

using h5::check;
using h5::Handle;

constexpr const char* kFormat = "impulse.dataset";
constexpr const char* kPartFormat = "impulse.dataset.part";

std::string index_name(int i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06d", i);
  return buf;
}

Handle group(hid_t parent, const std::string& name) {
  return Handle(check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name), H5Gclose);
}

void write_frames(hid_t g, const std::string& name, const std::vector<Positions>& frames, long nv) {
  std::vector<double> flat;
  flat.reserve(frames.size() * nv * 3);
  for (const auto& f : frames) flat.insert(flat.end(), f.data(), f.data() + f.size());
  h5::write_dataset(g, name, H5T_IEEE_F64LE, {frames.size(), hsize_t(nv), 3}, flat.data());
}

void write_trajectory_group(hid_t g, const DatasetTrajectory& t) {
  const hsize_t nv = t.rest.rows();
  h5::write_int_attribute(g, "index", t.index);
  h5::write_string_attribute(g, "seed", std::to_string(t.seed));
  h5::write_string_attribute(g, "body", t.shell ? "shell" : "solid");
  h5::write_double_attribute(g, "youngs_modulus", t.youngs_modulus);
  h5::write_double_attribute(g, "poisson_ratio", t.poisson_ratio);
  h5::write_double_attribute(g, "density", t.density);
  h5::write_double_attribute(g, "thickness", t.thickness);
  h5::write_double_attribute(g, "dt", t.dt);
  h5::write_string_attribute(g, "sample", t.sample.dump());
  h5::write_dataset(g, "rest_positions", H5T_IEEE_F64LE, {nv, 3}, t.rest.data());
  h5::write_dataset(g, "masses", H5T_IEEE_F64LE, {nv}, t.masses.data());
  std::vector<int> tets(t.tets.data(), t.tets.data() + t.tets.size());
  std::vector<int> tris(t.triangles.data(), t.triangles.data() + t.triangles.size());
  h5::write_dataset(g, "tets", H5T_STD_I32LE, {hsize_t(t.tets.rows()), 4}, tets.data());
  h5::write_dataset(g, "triangles", H5T_STD_I32LE, {hsize_t(t.triangles.rows()), 3}, tris.data());
  h5::write_dataset(g, "pins", H5T_STD_I32LE, {t.pins.size()}, t.pins.data());
  h5::write_dataset(g, "external_acceleration", H5T_IEEE_F64LE, {3}, t.gravity.data());
  if (t.ground) {  // the plane y = 0; absent in datasets without a ground
    h5::write_double_attribute(g, "ground_friction", t.ground->friction);
    h5::write_double_attribute(g, "ground_stiffness", t.ground->stiffness);
    h5::write_double_attribute(g, "ground_thickness", t.ground->thickness);
  }
  Handle frames = group(g, "frames");
  h5::write_dataset(frames, "time", H5T_IEEE_F64LE, {t.times.size()}, t.times.data());
  write_frames(frames, "x", t.x, nv);
  write_frames(frames, "v", t.v, nv);
}

DatasetGround read_ground(hid_t g) {
  const DatasetGround ground{h5::read_double_attribute(g, "ground_friction"),
                             h5::read_double_attribute(g, "ground_stiffness"),
                             h5::read_double_attribute(g, "ground_thickness")};
  if (!(ground.friction >= 0 && std::isfinite(ground.friction)))
    throw DatasetError("ground_friction must be a finite number >= 0");
  if (!(ground.stiffness > 0 && std::isfinite(ground.stiffness)))
    throw DatasetError("ground_stiffness must be a positive finite number");
  if (!(ground.thickness > 0 && std::isfinite(ground.thickness)))
    throw DatasetError("ground_thickness must be a positive finite number");
  return ground;
}

DatasetTrajectory read_trajectory_group(hid_t g, const std::string& where) {
  DatasetTrajectory t;
  try {
    t.index = int(h5::read_int_attribute(g, "index"));
    t.seed = std::stoull(h5::read_string_attribute(g, "seed"));
    t.shell = h5::read_string_attribute(g, "body") == "shell";
    t.youngs_modulus = h5::read_double_attribute(g, "youngs_modulus");
    t.poisson_ratio = h5::read_double_attribute(g, "poisson_ratio");
    t.density = h5::read_double_attribute(g, "density");
    t.thickness = h5::read_double_attribute(g, "thickness");
    t.dt = h5::read_double_attribute(g, "dt");
    t.sample = nlohmann::json::parse(h5::read_string_attribute(g, "sample"));
    std::vector<double> d;
    std::vector<long> l;
    std::vector<hsize_t> dims;
    h5::read_doubles(g, "rest_positions", &d, &dims);
    if (dims.size() != 2 || dims[1] != 3) throw DatasetError("rest_positions must be (V, 3)");
    const long nv = long(dims[0]);
    h5::require_finite(d, "rest_positions", 3);
    t.rest = Eigen::Map<Positions>(d.data(), nv, 3);
    h5::read_doubles(g, "masses", &d);
    if (long(d.size()) != nv) throw DatasetError("masses must have one entry per vertex");
    for (size_t k = 0; k < d.size(); ++k)
      if (!(d[k] > 0 && std::isfinite(d[k])))
        throw DatasetError("masses: vertex " + std::to_string(k) + " has mass " + std::to_string(d[k]) +
                           " (expected a positive finite number)");
    t.masses = Eigen::Map<Eigen::VectorXd>(d.data(), nv);
    auto read_elements = [&](const char* name, int cols, auto* out) {
      h5::read_ints(g, name, &l, &dims);
      if (dims.size() != 2 || (dims[0] > 0 && dims[1] != hsize_t(cols)))
        throw DatasetError(std::string(name) + " must be (n, " + std::to_string(cols) + ")");
      out->resize(dims[0], cols);
      h5::require_vertex_indices(l, name, nv);
      for (size_t k = 0; k < l.size(); ++k) (*out)(k / cols, k % cols) = int(l[k]);
    };
    read_elements("tets", 4, &t.tets);
    read_elements("triangles", 3, &t.triangles);
    h5::read_ints(g, "pins", &l);
    for (long p : l) {
      if (p < 0 || p >= nv) throw DatasetError("pin " + std::to_string(p) + " is outside the mesh");
      t.pins.push_back(int(p));
    }
    h5::read_doubles(g, "external_acceleration", &d);
    if (d.size() != 3) throw DatasetError("external_acceleration must have 3 entries");
    t.gravity = Vec3(d[0], d[1], d[2]);
    if (h5::has_attribute(g, "ground_friction")) t.ground = read_ground(g);
    h5::read_doubles(g, "frames/time", &t.times);
    std::vector<double> x, v;
    h5::read_doubles(g, "frames/x", &x, &dims);
    if (dims.size() != 3 || dims[0] != t.times.size() || long(dims[1]) != nv || dims[2] != 3)
      throw DatasetError("frames/x must be (frames, V, 3) with one frame per time");
    h5::read_doubles(g, "frames/v", &v, &dims);
    if (dims.size() != 3 || dims[0] != t.times.size() || long(dims[1]) != nv || dims[2] != 3)
      throw DatasetError("frames/v must be (frames, V, 3) with one frame per time");
    h5::require_finite(t.times, "frames/time");
    h5::require_finite(x, "frames/x (rows are frame * V + vertex)", 3);
    h5::require_finite(v, "frames/v (rows are frame * V + vertex)", 3);
    for (size_t f = 0; f < t.times.size(); ++f) {
      t.x.push_back(Eigen::Map<Positions>(x.data() + f * nv * 3, nv, 3));
      t.v.push_back(Eigen::Map<Positions>(v.data() + f * nv * 3, nv, 3));
    }
  } catch (const std::exception& e) {
    throw DatasetError(where + ": " + e.what());
  }
  return t;
}

void write_header(hid_t file, const DatasetHeader& h) {
  h5::write_string_attribute(file, "format", kFormat);
  h5::write_int_attribute(file, "format_version", 1);
  h5::write_string_attribute(file, "generator", h.generator);
  h5::write_string_attribute(file, "kind", h.kind);
  h5::write_string_attribute(file, "config", h.config);
  h5::write_string_attribute(file, "seed", std::to_string(h.seed));
  h5::write_int_attribute(file, "trajectories_in_config", h.total);
  h5::write_string_attribute(file, "shard", h.shard);
}

Handle open_read(const std::filesystem::path& path) {
  if (const std::string why = input_file_problem(path, "no such dataset file"); !why.empty())
    throw DatasetError(path.string() + ": " + why);
  return Handle(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), path.string() + ": not a readable HDF5 file"),
                H5Fclose);
}

}  // namespace

void write_trajectory_part(const std::filesystem::path& path, const DatasetTrajectory& t) {
  h5::write_file_atomically(path, "writing trajectory " + std::to_string(t.index), [&](hid_t file) {
    h5::write_string_attribute(file, "format", kPartFormat);
    Handle g = group(file, "trajectory");
    write_trajectory_group(g, t);
  });
}

void assemble_dataset(const std::filesystem::path& out, const DatasetHeader& header,
                      const std::vector<std::filesystem::path>& parts) {
  h5::QuietErrors quiet;
  std::vector<std::pair<int, std::filesystem::path>> indexed;
  for (const auto& p : parts) {
    Handle f = open_read(p);
    Handle g(check(H5Gopen2(f, "trajectory", H5P_DEFAULT), p.string() + ": no /trajectory"), H5Gclose);
    indexed.emplace_back(int(h5::read_int_attribute(g, "index")), p);
  }
  std::sort(indexed.begin(), indexed.end());
  h5::write_file_atomically(out, "assembling the dataset", [&](hid_t file) {
    write_header(file, header);
    Handle all = group(file, "trajectories");
    for (const auto& [index, p] : indexed) {
      Handle src = open_read(p);
      check(H5Ocopy(src, "trajectory", all, index_name(index).c_str(), H5P_DEFAULT, H5P_DEFAULT),
            "copy " + p.string());
    }
  });
}

Dataset read_dataset_in_process(const std::filesystem::path& path) {
  h5::QuietErrors quiet;
  Dataset d;
  try {
    Handle file = open_read(path);
    const std::string format = h5::has_attribute(file, "format") ? h5::read_string_attribute(file, "format") : "";
    if (format == kPartFormat) {
      Handle g(check(H5Gopen2(file, "trajectory", H5P_DEFAULT), "no /trajectory"), H5Gclose);
      d.trajectories.push_back(read_trajectory_group(g, path.string() + ":/trajectory"));
      return d;
    }
    if (format != kFormat) throw DatasetError("not an impulse dataset (attribute 'format' is not '" + std::string(kFormat) + "')");
    d.header.kind = h5::read_string_attribute(file, "kind");
    d.header.generator = h5::read_string_attribute(file, "generator");
    d.header.config = h5::read_string_attribute(file, "config");
    d.header.seed = std::stoul(h5::read_string_attribute(file, "seed"));
    d.header.total = int(h5::read_int_attribute(file, "trajectories_in_config"));
    d.header.shard = h5::read_string_attribute(file, "shard");
    if (!h5::exists(file, "trajectories")) throw DatasetError("missing group /trajectories");
    Handle all(check(H5Gopen2(file, "trajectories", H5P_DEFAULT), "open /trajectories"), H5Gclose);
    for (const auto& name : h5::children(all)) {
      Handle g(check(H5Gopen2(all, name.c_str(), H5P_DEFAULT), "open " + name), H5Gclose);
      d.trajectories.push_back(read_trajectory_group(g, "/trajectories/" + name));
    }
  } catch (const DatasetError& e) {
    throw DatasetError(std::string(e.what()).rfind(path.string(), 0) == 0 ? e.what() : path.string() + ": " + e.what());
  } catch (const std::exception& e) {
    throw DatasetError(path.string() + ": " + e.what());
  }
  return d;
}

bool is_dataset_file(const std::filesystem::path& path) {
  if (!input_file_problem(path, "missing").empty()) return false;  // never open a FIFO or a device
  h5::QuietErrors quiet;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return false;
  const bool yes = h5::has_attribute(f, "format") &&
                   h5::read_string_attribute(f, "format").rfind("impulse.dataset", 0) == 0;
  H5Fclose(f);
  return yes;
}

void merge_datasets(const std::filesystem::path& out, const std::vector<std::filesystem::path>& inputs) {
  h5::QuietErrors quiet;
  if (inputs.empty()) throw DatasetError("nothing to merge");
  DatasetHeader header;
  std::vector<std::pair<int, std::pair<std::filesystem::path, std::string>>> groups;
  for (size_t k = 0; k < inputs.size(); ++k) {
    Handle f = open_read(inputs[k]);
    if (!h5::has_attribute(f, "format") || h5::read_string_attribute(f, "format") != kFormat)
      throw DatasetError(inputs[k].string() + ": not an impulse dataset");
    DatasetHeader h{h5::read_string_attribute(f, "kind"), h5::read_string_attribute(f, "generator"),
                    h5::read_string_attribute(f, "config"), std::stoul(h5::read_string_attribute(f, "seed")),
                    int(h5::read_int_attribute(f, "trajectories_in_config")), ""};
    if (k == 0) header = h;
    else if (h.config != header.config || h.seed != header.seed || h.generator != header.generator)
      throw DatasetError(inputs[k].string() + ": was generated from another config, seed or generator than " +
                         inputs[0].string());
    Handle all(check(H5Gopen2(f, "trajectories", H5P_DEFAULT), inputs[k].string() + ": no /trajectories"), H5Gclose);
    for (const auto& name : h5::children(all)) groups.push_back({std::stoi(name), {inputs[k], name}});
  }
  std::sort(groups.begin(), groups.end());
  for (size_t k = 1; k < groups.size(); ++k)
    if (groups[k].first == groups[k - 1].first)
      throw DatasetError("trajectory " + std::to_string(groups[k].first) + " is in both " +
                         groups[k - 1].second.first.string() + " and " + groups[k].second.first.string());
  header.shard = "";
  h5::write_file_atomically(out, "merging datasets", [&](hid_t file) {
    write_header(file, header);
    Handle all = group(file, "trajectories");
    for (const auto& [index, src] : groups) {
      Handle f = open_read(src.first);
      check(H5Ocopy(f, ("trajectories/" + src.second).c_str(), all, src.second.c_str(), H5P_DEFAULT, H5P_DEFAULT),
            "copy trajectory " + src.second);
    }
  });
}

Dataset read_dataset(const std::filesystem::path& path) {
  return read_guarded<DatasetError>(path, "dataset", [&] { return read_dataset_in_process(path); });
}

}  // namespace impulse
