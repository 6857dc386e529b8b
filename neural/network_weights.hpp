#pragma once
// The parameters of a MomentumGNN or MeshGraphNets network, in memory. The
// HDF5 file format (docs/file-formats.md) is read and written by
// io/weights_file.hpp; this header is what the steppers consume.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "neural/mlp.hpp"

namespace impulse {

enum class NetworkKind { MomentumGnn, MeshGraphNet };
enum class NetworkBody { Solid, Shell };

std::string to_string(NetworkKind k);  ///< "momentum-gnn", "mgn"
std::string to_string(NetworkBody b);  ///< "solid", "shell"

/// A closed range [lo, hi] of a scene quantity the network was trained on.
struct TrainedRange {
  double lo = 0.0, hi = 0.0;
  bool contains(double x, double rel_tol = 1e-9) const {
    return x >= lo - rel_tol * std::abs(lo) && x <= hi + rel_tol * std::abs(hi);
  }
};

struct NetworkLayer {
  Mlp edge;     ///< f_edge (eqs. 1, 20)
  Mlp node;     ///< f_vertex (eq. 3)
  Mlp stretch;  ///< MomentumGNN: per-edge stretch decoder (eq. 15)
  Mlp bend;     ///< MomentumGNN shells: per-hinge bend decoder (eq. 17)
};

struct NetworkWeights {
  static constexpr int kFormatVersion = 1;
  NetworkKind kind = NetworkKind::MomentumGnn;
  NetworkBody body = NetworkBody::Solid;
  int latent = 128;
  std::vector<std::string> node_features, edge_features;
  /// Feature normalization: (f - mean) / std (std 0 is treated as 1).
  VectorF node_mean, node_std, edge_mean, edge_std;
  Mlp node_encoder, edge_encoder;
  std::vector<NetworkLayer> layers;
  Mlp decoder;  ///< MeshGraphNets: per-vertex acceleration decoder
  /// MomentumGNN: every layer's stretch and bend weights are taken relative to
  /// the network's weights on the undeformed state (docs/neural.md, "Rest
  /// anchoring"); file attribute "rest_anchored" (absent = false).
  bool rest_anchored = false;
  /// Ranges of scene quantities seen in training: keys "edge_length" (m),
  /// "youngs_modulus" (Pa), "poisson_ratio", "density" (kg/m^3), "thickness"
  /// (m, shells), "dt" (s).
  std::map<std::string, TrainedRange> ranges;
  nlohmann::json recipe = nlohmann::json::object();      ///< training recipe
  nlohmann::json provenance = nlohmann::json::object();  ///< data and code provenance

  int layer_count() const { return int(layers.size()); }
  /// The column of kVolumeRatioFeature in the edge features, -1 when the
  /// network does not read it (MomentumGNN solids, optional).
  int volume_ratio_column() const;
  bool reads_volume_ratio() const { return volume_ratio_column() >= 0; }
  /// The column of kEdgeVolumeFactorFeature, -1 when the network does not read
  /// it (MomentumGNN solids, optional).
  int volume_factor_column() const;
  bool reads_volume_factor() const { return volume_factor_column() >= 0; }
};

/// The optional orientation input of MomentumGNN solids: per edge, the smallest
/// volume ratio J = V(x) / V_rest (= det F) of the tets around it, at the
/// momentum step (and at x^(l-1) in every layer, eq. 20). Edge strains alone
/// cannot tell a tet from its mirror image (an inverted tet can have its rest
/// edge lengths); J <= 0 can. An impulse extension, not in the paper
/// (docs/neural.md).
inline constexpr char kVolumeRatioFeature[] = "min_volume_ratio_momentum_step";

/// The optional rest-mesh input of MomentumGNN solids: per edge, log10 r_e,
/// the edge volume factor of MeshGraph::edge_volume_factor. An edge's
/// stiffness-to-mass ratio is about E / (rho l_e^2) r_e; E, rho and l_e are
/// inputs, r_e is what sets an irregular mesh (slivers, graded sizes) apart
/// from a regular one (docs/training.md, "Rest meshes with slivers"). A
/// constant of the rest mesh, rigid-motion invariant: an encoder input only,
/// not a per-layer one. After kVolumeRatioFeature when both are read. An
/// impulse extension, not in the paper (docs/neural.md).
inline constexpr char kEdgeVolumeFactorFeature[] = "log10_edge_volume_factor";

/// The feature names a network of this kind and body expects, in order.
std::vector<std::string> expected_node_features(NetworkKind k, NetworkBody b);
std::vector<std::string> expected_edge_features(NetworkKind k, NetworkBody b, bool volume_ratio = false,
                                                bool volume_factor = false);
/// Extra per-layer edge inputs (eq. 20) of MomentumGNN: recomputed strain (and
/// dihedral deviation for shells, volume ratio for solids that read it).
int layer_geometry_inputs(NetworkKind k, NetworkBody b, bool volume_ratio = false);

/// The same network with every layer's bf16 weight copy made (Linear::use_bf16):
/// its products then run in bf16 with float32 accumulation (NeuralOptions::bf16).
NetworkWeights with_bf16_products(NetworkWeights w);

/// Checks that every matrix has the shape the kind, body, latent size and layer
/// count imply; throws std::invalid_argument saying what differs.
void validate_layout(const NetworkWeights& w);

/// Randomly initialized weights (PyTorch's nn.Linear default: U(-1/sqrt(in),
/// 1/sqrt(in))), LayerNorm gamma 1, beta 0; `output_scale` multiplies the last
/// layer of every decoder (large values make large corrections, for tests).
NetworkWeights random_weights(NetworkKind k, NetworkBody b, int latent, int layers, unsigned seed,
                              double output_scale, bool volume_ratio = false, bool volume_factor = false);

}  // namespace impulse
