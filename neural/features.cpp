#include "neural/features.hpp"

#include <algorithm>
#include <cmath>

#include "neural/hinge_batch.hpp"
#include "sim/dihedral_angle.hpp"

namespace impulse {
namespace {

Vec3 at(const Positions& x, int i) { return x.row(i).transpose(); }

}  // namespace

MatrixF material_node_columns(const Model& model, NetworkBody body) {
  const int cols = body == NetworkBody::Shell ? 5 : 4;
  MatrixF f(model.vertex_count(), cols);
  for (const Body& b : model.bodies()) {
    const bool shell = b.kind == BodyKind::Shell;
    const double E = shell ? b.shell.youngs_modulus : b.solid.youngs_modulus;
    const double nu = shell ? b.shell.poisson_ratio : b.solid.poisson_ratio;
    const double rho = shell ? b.shell.density : b.solid.density;
    for (int i = b.first_vertex; i < b.first_vertex + b.vertex_count; ++i) {
      f(i, 0) = float(std::log10(E));
      f(i, 1) = float(nu);
      f(i, 2) = float(std::log10(rho));
      if (body == NetworkBody::Shell) f(i, 3) = float(std::log10(shell ? b.shell.thickness : 1.0));
      f(i, cols - 1) = float(std::log10(model.dt()));
    }
  }
  return f;
}

void normalize_columns(const VectorF& mean, const VectorF& std, MatrixF* f) {
  for (int c = 0; c < f->cols(); ++c) {
    const float s = std[c] > 0 ? std[c] : 1.0f;
    f->col(c) = (f->col(c).array() - mean[c]) / s;
  }
}

MatrixF momentum_gnn_node_features(const Model& model, const NetworkWeights& w,
                                   const std::vector<char>& pinned) {
  const MatrixF mat = material_node_columns(model, w.body);
  MatrixF f(model.vertex_count(), 1 + mat.cols());
  for (int i = 0; i < model.vertex_count(); ++i) f(i, 0) = pinned[i] ? 1.0f : 0.0f;
  f.rightCols(mat.cols()) = mat;
  normalize_columns(w.node_mean, w.node_std, &f);
  return f;
}

void edge_geometry(const MeshGraph& g, const Positions& x, std::vector<double>* strain,
                   std::vector<double>* dihedral_deviation) {
  const size_t E = g.edges.size();
  strain->resize(E);
  for_each_index(E, [&](size_t e) {
    (*strain)[e] = (x.row(g.edges[e][0]) - x.row(g.edges[e][1])).norm() / g.rest_length[e] - 1.0;
  });
  if (dihedral_deviation) hinge_geometry(g, x, dihedral_deviation, nullptr);
}

void hinge_geometry(const MeshGraph& g, const Positions& x, std::vector<double>* dihedral_deviation,
                    std::vector<HingeGradient>* gradient) {
  dihedral_deviation->assign(g.edges.size(), 0.0);
  if (gradient) gradient->resize(g.hinges.size());
  const size_t H = g.hinges.size(), batches = (H + kHingeBatch - 1) / kHingeBatch;
  for_each_index(batches, kHingeBatchesPerChunk, [&](size_t batch) {  // one hinge per edge at most
    const size_t first = batch * kHingeBatch;
    const int count = int(std::min<size_t>(kHingeBatch, H - first));
    double theta[kHingeBatch];
    bool valid[kHingeBatch];
    hinge_angles_batch(x, &g.hinges[first], count, theta, valid, gradient ? &(*gradient)[first] : nullptr);
    for (int k = 0; k < count; ++k)
      if (valid[k]) (*dihedral_deviation)[g.hinge_edge[first + k]] = wrap_angle(theta[k] - g.rest_angle[first + k]);
  });
}

void edge_min_volume_ratio(const MeshGraph& g, const Positions& x, std::vector<double>* ratio) {
  std::vector<double> J(g.tets.size());
  for_each_index(g.tets.size(), [&](size_t t) { J[t] = signed_tet_volume(x, g.tets[t]) / g.tet_rest_volume[t]; });
  ratio->assign(g.edges.size(), 1.0);
  for_each_index(g.edges.size(), [&](size_t e) {
    for (int k = g.edge_tet_offset[e]; k < g.edge_tet_offset[e + 1]; ++k)
      (*ratio)[e] = k == g.edge_tet_offset[e] ? J[g.edge_tet[k]] : std::min((*ratio)[e], J[g.edge_tet[k]]);
  });
}

MomentumGnnEdgeFeatures::MomentumGnnEdgeFeatures(const MeshGraph& g, const NetworkWeights& w) : w_(w) {
  const bool shell = w.body == NetworkBody::Shell;
  const int vr = w.volume_ratio_column(), vf = w.volume_factor_column();
  const int E = int(g.edges.size());
  rest_.resize(2 * E, int(w.edge_features.size()));
  for_each_index(E, [&](size_t e) {
    for (size_t d = 2 * e; d < 2 * e + 2; ++d) {
      rest_(d, 0) = normalized_edge_feature(w, std::log10(g.rest_length[e]), 0);
      rest_(d, 1) = normalized_edge_feature(w, 0.0, 1);
      rest_(d, 2) = normalized_edge_feature(w, 0.0, 2);
      if (shell) {
        const int h = g.edge_hinge[e];
        rest_(d, 3) = normalized_edge_feature(w, 0.0, 3);
        rest_(d, 4) = normalized_edge_feature(w, h >= 0 ? float(g.rest_angle[h]) : 0.0f, 4);
        rest_(d, 5) = normalized_edge_feature(w, h >= 0 ? 1.0 : 0.0, 5);
      }
      if (vr >= 0) rest_(d, vr) = normalized_edge_feature(w, 1.0, vr);
      if (vf >= 0) rest_(d, vf) = normalized_edge_feature(w, std::log10(g.edge_volume_factor[e]), vf);
    }
  });
}

void MomentumGnnEdgeFeatures::fill(const std::vector<double>& strain_m, const std::vector<double>& strain_n,
                                   const std::vector<double>& dihedral, const std::vector<double>& ratio,
                                   MatrixF* f) const {
  const bool shell = w_.body == NetworkBody::Shell;
  const int vr = w_.volume_ratio_column();
  *f = rest_;  // one bulk copy; then the deformation columns
  for_each_index(size_t(rest_.rows()) / 2, [&](size_t e) {
    for (Eigen::Index d = 2 * Eigen::Index(e); d < 2 * Eigen::Index(e) + 2; ++d) {
      (*f)(d, 1) = normalized_edge_feature(w_, strain_m[e], 1);
      (*f)(d, 2) = normalized_edge_feature(w_, strain_n[e], 2);
      if (shell) (*f)(d, 3) = normalized_edge_feature(w_, dihedral[e], 3);
      if (vr >= 0) (*f)(d, vr) = normalized_edge_feature(w_, ratio[e], vr);
    }
  });
}

MatrixF mgn_node_features(const Model& model, const NetworkWeights& w,
                          const std::vector<char>& pinned, const Positions& v_start) {
  const MatrixF mat = material_node_columns(model, w.body);
  MatrixF f(model.vertex_count(), 4 + mat.cols());
  for (int i = 0; i < model.vertex_count(); ++i) {
    for (int c = 0; c < 3; ++c) f(i, c) = float(v_start(i, c) * model.dt());
    f(i, 3) = pinned[i] ? 1.0f : 0.0f;
  }
  f.rightCols(mat.cols()) = mat;
  normalize_columns(w.node_mean, w.node_std, &f);
  return f;
}

MatrixF mgn_edge_features(const MeshGraph& g, const NetworkWeights& w, const Positions& rest,
                          const Positions& x_m) {
  const int D = g.directed_edge_count();
  MatrixF f(D, 8);
  for_each_index(D, [&](size_t directed) {
    const int d = int(directed), i = g.receiver(d), j = g.sender(d);
    const Vec3 dx = at(x_m, j) - at(x_m, i), dX = at(rest, j) - at(rest, i);
    for (int c = 0; c < 3; ++c) {
      f(d, c) = float(dx[c]);
      f(d, 4 + c) = float(dX[c]);
    }
    f(d, 3) = float(dx.norm());
    f(d, 7) = float(dX.norm());
  });
  normalize_columns(w.edge_mean, w.edge_std, &f);
  return f;
}

}  // namespace impulse
