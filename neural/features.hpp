#pragma once
// Network input features (docs/neural.md lists them with units). All are
// normalized as (f - mean) / std with the statistics stored in the weights.
//
// MomentumGNN (invariant to rigid motions, so the stepper is equivariant):
//   node: pinned (0/1), log10 E, nu, log10 rho, [log10 h for shells], log10 dt
//   edge: log10 rest length, strain at the momentum step l(x_m)/l_rest - 1,
//         strain at the start of the step (with the previous one it carries the
//         rate of stretch), [shells: dihedral deviation theta(x_m) - theta_rest,
//         rest dihedral, is-hinge flag], [solids, optional: the smallest volume
//         ratio J(x_m) of the edge's tets, kVolumeRatioFeature], [solids,
//         optional: log10 of the edge volume factor r_e of the rest mesh,
//         kEdgeVolumeFactorFeature; the same in the rest-anchoring pass]
//   per-layer geometry (eq. 20): strain, [dihedral deviation], [volume ratio]
//         at x^(l-1), normalized with the statistics of the momentum-step columns.
// MeshGraphNets (world frame, not invariant; trained with random rotations):
//   node: v_n dt (3), pinned, log10 E, nu, log10 rho, [log10 h], log10 dt
//   edge (directed i <- j): x_m,j - x_m,i (3) and its norm, X_j - X_i (3, rest) and its norm
#include <tbb/parallel_for.h>

#include <utility>

#include "neural/mesh_graph.hpp"
#include "neural/network_weights.hpp"
#include "sim/dihedral_angle.hpp"

namespace impulse {

/// The smallest chunk for_each_index gives a thread (a range below twice it
/// runs on the calling thread). On this 2-core VM a parallel region costs
/// about 5 us plus moving its outputs between the cores: the per-edge loops of
/// a 1.5k-edge cloth (strains, impulses) ran faster serial (cloth_swing's
/// impulses 0.38 -> 0.21 ms per step), while the Armadillo's 100k-edge loops
/// still split.
constexpr size_t kIndexGrain = 8192;
/// The same for the hinge batches (neural/hinge_batch.hpp), each some 0.2 us.
constexpr size_t kHingeBatchesPerChunk = 256;

/// body(i) for i in [0, n), in parallel in chunks of at least `grain`: for
/// loops whose iterations write disjoint entries, so the result does not
/// depend on the thread count.
template <class Body>
void for_each_index(size_t n, size_t grain, Body&& body) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) body(i);
  });
}

template <class Body>
void for_each_index(size_t n, Body&& body) {
  for_each_index(n, kIndexGrain, std::forward<Body>(body));
}

/// Per-node material and dt inputs shared by both networks (raw, not normalized).
MatrixF material_node_columns(const Model& model, NetworkBody body);

/// Normalizes columns in place: (f - mean) / std (std 0 counts as 1).
void normalize_columns(const VectorF& mean, const VectorF& std, MatrixF* f);

MatrixF momentum_gnn_node_features(const Model& model, const NetworkWeights& w,
                                   const std::vector<char>& pinned);
/// One input column normalized as the weights' statistics say: (float(value) -
/// mean[c]) / std[c], std 0 counting as 1 (bitwise what normalize_columns gives).
inline float normalized_edge_feature(const NetworkWeights& w, double value, int column) {
  return (float(value) - w.edge_mean[column]) / (w.edge_std[column] > 0 ? w.edge_std[column] : 1.0f);
}

/// MomentumGNN's directed edge features (2E rows; both directions of an edge
/// are equal). The columns that depend only on the rest mesh (log10 rest
/// length, rest dihedral, is-hinge, log10 volume factor) are computed and
/// normalized once, when the graph is bound; fill() copies them and writes the
/// columns of a deformation. The result is bitwise that of building every
/// column and normalizing it (the computation before 2026-12-24, which took
/// 4E logarithms per network pass).
class MomentumGnnEdgeFeatures {
 public:
  MomentumGnnEdgeFeatures(const MeshGraph& g, const NetworkWeights& w);
  /// The features of the undeformed state: strains 0, dihedral deviation 0,
  /// volume ratio 1 (rest lengths, rest angles, is-hinge and volume factors as
  /// they are): the input of the rest-anchoring pass (NetworkWeights::rest_anchored).
  const MatrixF& rest() const { return rest_; }
  /// The features of a deformation, per undirected edge: strain at x_m and at
  /// the step's start, dihedral deviation at x_m (read for shells), smallest
  /// volume ratio at x_m (read where the weights have that column).
  void fill(const std::vector<double>& strain_m, const std::vector<double>& strain_n,
            const std::vector<double>& dihedral, const std::vector<double>& ratio, MatrixF* f) const;

 private:
  const NetworkWeights& w_;
  MatrixF rest_;
};

/// Strain and dihedral deviation of every undirected edge at x (dihedral 0 for
/// edges without a hinge), the raw values of eq. 20.
void edge_geometry(const MeshGraph& g, const Positions& x, std::vector<double>* strain,
                   std::vector<double>* dihedral_deviation);

/// Per hinge h at x, in parallel: its dihedral deviation wrap(theta - theta_rest)
/// at its edge (dihedral_deviation, per undirected edge, 0 for edges without a
/// hinge) and, with `gradient`, d theta / dx (H entries). A degenerate hinge
/// counts as at its rest angle, with a zero gradient.
void hinge_geometry(const MeshGraph& g, const Positions& x, std::vector<double>* dihedral_deviation,
                    std::vector<HingeGradient>* gradient);
/// Per undirected edge, min over its tets of J = V(x) / V_rest (1 for edges
/// without tets): negative where a tet around the edge is inside out.
void edge_min_volume_ratio(const MeshGraph& g, const Positions& x, std::vector<double>* ratio);

MatrixF mgn_node_features(const Model& model, const NetworkWeights& w,
                          const std::vector<char>& pinned, const Positions& v_start);
MatrixF mgn_edge_features(const MeshGraph& g, const NetworkWeights& w, const Positions& rest,
                          const Positions& x_m);

}  // namespace impulse
