#include "io/weights_file.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <system_error>

#include "io/hdf5_util.hpp"
#include "io/input_file.hpp"
#include "io/guarded_read.hpp"

namespace impulse {
namespace {

using h5::check;
using h5::Handle;

constexpr const char* kFormat = "impulse.weights";

Handle make_group(hid_t parent, const std::string& name) {
  return Handle(check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                      "create group " + name),
                H5Gclose);
}

void write_floats(hid_t parent, const std::string& name, const float* data,
                  std::vector<hsize_t> dims) {
  Handle space(check(H5Screate_simple(int(dims.size()), dims.data(), nullptr), name), H5Sclose);
  Handle set(check(H5Dcreate2(parent, name.c_str(), H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT,
                              H5P_DEFAULT),
                   "create " + name),
             H5Dclose);
  check(H5Dwrite(set, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write " + name);
}

// A weight as the file stores it: out x in, row-major (PyTorch's layout).
void write_weight(hid_t group, const char* name, const Linear& l) {
  const MatrixF row_major = l.weight;  // Linear::weight is column-major in memory
  write_floats(group, name, row_major.data(), {hsize_t(l.out()), hsize_t(l.in())});
}

void write_mlp(hid_t parent, const std::string& name, const Mlp& m) {
  Handle g = make_group(parent, name);
  write_weight(g, "hidden_weight", m.hidden);
  write_floats(g, "hidden_bias", m.hidden.bias.data(), {hsize_t(m.hidden.out())});
  write_weight(g, "output_weight", m.output);
  write_floats(g, "output_bias", m.output.bias.data(), {hsize_t(m.output.out())});
  if (m.has_norm) {
    write_floats(g, "norm_gamma", m.norm.gamma.data(), {hsize_t(m.norm.gamma.size())});
    write_floats(g, "norm_beta", m.norm.beta.data(), {hsize_t(m.norm.beta.size())});
  }
}

/// Reads a float dataset of rank 1 or 2.
MatrixF read_floats(hid_t file, const std::string& path, int rank) {
  if (!h5::exists(file, path)) throw WeightsError("missing dataset " + path);
  Handle set(check(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open " + path), H5Dclose);
  Handle space(check(H5Dget_space(set), path), H5Sclose);
  const int r = H5Sget_simple_extent_ndims(space);
  if (r != rank)
    throw WeightsError(path + " has rank " + std::to_string(r) + ", expected " + std::to_string(rank));
  hsize_t dims[2] = {1, 1};
  H5Sget_simple_extent_dims(space, dims, nullptr);
  if (dims[0] * dims[1] > (hsize_t(1) << 31)) throw WeightsError(path + " is implausibly large");
  MatrixF m(dims[0], rank == 2 ? dims[1] : 1);
  if (m.size() > 0)
    check(H5Dread(set, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, m.data()), "read " + path);
  return m;
}

VectorF read_vector(hid_t file, const std::string& path) {
  const MatrixF m = read_floats(file, path, 1);
  return Eigen::Map<const VectorF>(m.data(), m.size());
}

/// Weights files are small: the shipped ones 0.4-0.5 MB, random weights at
/// the paper's size (latent 128, 20 layers) 11-12 MB. One under this size
/// is read into memory whole when it is opened (HDF5's core driver, no backing
/// store), one read instead of about 700 small ones for its metadata and
/// datasets: `impulse weights info` on an 11 MB file takes 58.0-59.6 ms
/// instead of 62.7-64.6, and no change is measurable on the shipped files
/// (docs/performance.md, "HDF5 linked statically, and malloc's blocks on its
/// heaps"). A larger file is read through the default driver.
constexpr std::uintmax_t kWeightsReadWholeBytes = std::uintmax_t(64) << 20;

/// The file access list for reading the weights file `path`.
Handle weights_file_access(const std::filesystem::path& path) {
  Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), "file access list"), H5Pclose);
  std::error_code error;
  const std::uintmax_t bytes = std::filesystem::file_size(path, error);
  if (!error && bytes < kWeightsReadWholeBytes)
    check(H5Pset_fapl_core(fapl, std::size_t(1) << 20, false), "read the file into memory");
  return fapl;
}

Mlp read_mlp(hid_t file, const std::string& path, bool norm) {
  Mlp m;
  m.hidden.weight = read_floats(file, path + "/hidden_weight", 2);
  m.hidden.bias = read_vector(file, path + "/hidden_bias");
  m.output.weight = read_floats(file, path + "/output_weight", 2);
  m.output.bias = read_vector(file, path + "/output_bias");
  m.has_norm = norm;
  if (norm) {
    m.norm.gamma = read_vector(file, path + "/norm_gamma");
    m.norm.beta = read_vector(file, path + "/norm_beta");
  }
  return m;
}

std::string layer_path(int l) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "layers/%03d", l);
  return buf;
}

nlohmann::json ranges_json(const std::map<std::string, TrainedRange>& ranges) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, r] : ranges)
    j[k] = {std::isfinite(r.lo) ? nlohmann::json(r.lo) : nlohmann::json(nullptr),
            std::isfinite(r.hi) ? nlohmann::json(r.hi) : nlohmann::json(nullptr)};
  return j;
}

std::string json_attribute(hid_t file, const std::string& name) {
  if (!h5::has_attribute(file, name)) throw WeightsError("missing attribute '" + name + "'");
  return h5::read_string_attribute(file, name);
}

}  // namespace

void write_weights(const std::filesystem::path& path, const NetworkWeights& w) {
  validate_layout(w);
  h5::write_file_atomically(path, "writing the weights", [&](hid_t file) {
    h5::write_string_attribute(file, "format", kFormat);
    h5::write_int_attribute(file, "format_version", NetworkWeights::kFormatVersion);
    h5::write_string_attribute(file, "model", to_string(w.kind));
    h5::write_string_attribute(file, "body", to_string(w.body));
    h5::write_int_attribute(file, "latent", w.latent);
    h5::write_int_attribute(file, "layers", w.layer_count());
    h5::write_string_attribute(file, "node_features", nlohmann::json(w.node_features).dump());
    h5::write_string_attribute(file, "edge_features", nlohmann::json(w.edge_features).dump());
    h5::write_string_attribute(file, "ranges", ranges_json(w.ranges).dump());
    h5::write_string_attribute(file, "recipe", w.recipe.dump());
    h5::write_string_attribute(file, "provenance", w.provenance.dump());
    if (w.rest_anchored) h5::write_int_attribute(file, "rest_anchored", 1);
    {
      Handle norm = make_group(file, "normalization");
      write_floats(norm, "node_mean", w.node_mean.data(), {hsize_t(w.node_mean.size())});
      write_floats(norm, "node_std", w.node_std.data(), {hsize_t(w.node_std.size())});
      write_floats(norm, "edge_mean", w.edge_mean.data(), {hsize_t(w.edge_mean.size())});
      write_floats(norm, "edge_std", w.edge_std.data(), {hsize_t(w.edge_std.size())});
    }
    {
      Handle enc = make_group(file, "encoder");
      write_mlp(enc, "node", w.node_encoder);
      write_mlp(enc, "edge", w.edge_encoder);
    }
    {
      Handle layers = make_group(file, "layers");
      for (int l = 0; l < w.layer_count(); ++l) {
        Handle g = make_group(file, layer_path(l));
        write_mlp(g, "edge", w.layers[l].edge);
        write_mlp(g, "node", w.layers[l].node);
        if (w.kind == NetworkKind::MomentumGnn) {
          write_mlp(g, "stretch", w.layers[l].stretch);
          if (w.body == NetworkBody::Shell) write_mlp(g, "bend", w.layers[l].bend);
        }
      }
    }
    if (w.kind == NetworkKind::MeshGraphNet) write_mlp(file, "decoder", w.decoder);
  });
}

NetworkWeights read_weights_in_process(const std::filesystem::path& path, std::optional<NetworkKind> expected) {
  const std::string name = path.string();
  if (const std::string why = input_file_problem(path, "no such weights file"); !why.empty())
    throw WeightsError(name + ": " + why);
  h5::QuietErrors quiet;
  NetworkWeights w;
  try {
    const Handle access = weights_file_access(path);
    Handle file(check(H5Fopen(name.c_str(), H5F_ACC_RDONLY, access), "not a readable HDF5 file"), H5Fclose);
    if (!h5::has_attribute(file, "format") || h5::read_string_attribute(file, "format") != kFormat)
      throw WeightsError("not an impulse weights file (attribute 'format' is not '" +
                         std::string(kFormat) + "')");
    const long version = h5::read_int_attribute(file, "format_version");
    if (version != NetworkWeights::kFormatVersion)
      throw WeightsError("format_version " + std::to_string(version) + ", this build reads " +
                         std::to_string(NetworkWeights::kFormatVersion));
    const std::string model = json_attribute(file, "model"), body = json_attribute(file, "body");
    if (model != "momentum-gnn" && model != "mgn")
      throw WeightsError("model '" + model + "' is not momentum-gnn or mgn");
    if (body != "solid" && body != "shell") throw WeightsError("body '" + body + "' is not solid or shell");
    w.kind = model == "mgn" ? NetworkKind::MeshGraphNet : NetworkKind::MomentumGnn;
    w.body = body == "shell" ? NetworkBody::Shell : NetworkBody::Solid;
    if (expected && *expected != w.kind)
      throw WeightsError("holds " + model + " weights, but the stepper needs " + to_string(*expected) +
                         " weights");
    w.latent = int(h5::read_int_attribute(file, "latent"));
    const long layers = h5::read_int_attribute(file, "layers");
    if (layers < 1 || layers > 1000) throw WeightsError("implausible layer count " + std::to_string(layers));
    w.node_features = nlohmann::json::parse(json_attribute(file, "node_features")).get<std::vector<std::string>>();
    w.edge_features = nlohmann::json::parse(json_attribute(file, "edge_features")).get<std::vector<std::string>>();
    const nlohmann::json ranges = nlohmann::json::parse(json_attribute(file, "ranges"));
    for (const auto& [k, v] : ranges.items()) {
      const double inf = std::numeric_limits<double>::infinity();
      w.ranges[k] = {v.at(0).is_null() ? -inf : v.at(0).get<double>(),
                     v.at(1).is_null() ? inf : v.at(1).get<double>()};
    }
    w.recipe = nlohmann::json::parse(json_attribute(file, "recipe"));
    w.provenance = nlohmann::json::parse(json_attribute(file, "provenance"));
    w.rest_anchored = h5::has_attribute(file, "rest_anchored") && h5::read_int_attribute(file, "rest_anchored") != 0;
    w.node_mean = read_vector(file, "normalization/node_mean");
    w.node_std = read_vector(file, "normalization/node_std");
    w.edge_mean = read_vector(file, "normalization/edge_mean");
    w.edge_std = read_vector(file, "normalization/edge_std");
    w.node_encoder = read_mlp(file, "encoder/node", true);
    w.edge_encoder = read_mlp(file, "encoder/edge", true);
    for (int l = 0; l < layers; ++l) {
      NetworkLayer L;
      const std::string p = layer_path(l);
      L.edge = read_mlp(file, p + "/edge", true);
      L.node = read_mlp(file, p + "/node", true);
      if (w.kind == NetworkKind::MomentumGnn) {
        L.stretch = read_mlp(file, p + "/stretch", false);
        if (w.body == NetworkBody::Shell) L.bend = read_mlp(file, p + "/bend", false);
      }
      w.layers.push_back(std::move(L));
    }
    if (w.kind == NetworkKind::MeshGraphNet) w.decoder = read_mlp(file, "decoder", false);
    validate_layout(w);
  } catch (const std::exception& e) {
    throw WeightsError(name + ": " + e.what());
  }
  return w;
}

NetworkWeights read_weights(const std::filesystem::path& path, std::optional<NetworkKind> expected) {
  return read_guarded<WeightsError>(path, "weights", [&] { return read_weights_in_process(path, expected); });
}

}  // namespace impulse
