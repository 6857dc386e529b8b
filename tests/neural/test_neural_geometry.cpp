// Equivariance of MomentumGNN, the dihedral-angle gradient, the rank of the
// stretch basis, and the velocity projection.
#include <cmath>
#include <cstring>
#include <algorithm>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "neural/features.hpp"
#include "neural/mesh_graph.hpp"
#include "neural/momentum_gnn_stepper.hpp"
#include "neural/velocity_projection.hpp"
#include "sim/dihedral_angle.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

/// A 2x2x2-cell cube (solid) or a 4x4 sheet (shell), 0.2-0.4 m, dt 0.01 s.
Model small_body_model(NetworkBody body) {
  if (body == NetworkBody::Solid) return cube_model(2, 0.2, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero());
  const TriMesh s = grid_sheet(4, 4, 0.4, 0.4);
  ModelBuilder b;
  b.add_shell("sheet", s.vertices, s.triangles, {1e5, 0.3, 1e-3, 200.0, 1.0});
  b.set_time_step(0.01);
  return b.build();
}

TEST(Equivariance, RigidMotionOfTheInputMovesTheStepAlike) {
  for (int variant = 0; variant < 4; ++variant) {
    const NetworkBody body = variant == 1 ? NetworkBody::Shell : NetworkBody::Solid;
    const bool volume_ratio = variant == 2;   // J is invariant too
    const bool volume_factor = variant == 3;  // a rest-mesh constant
    SCOPED_TRACE(to_string(body) + (volume_ratio ? " with the volume ratio" : "") +
                 (volume_factor ? " with the volume factor" : ""));
    const Model m = small_body_model(body);
    auto w = std::make_shared<const NetworkWeights>(
        random_weights(NetworkKind::MomentumGnn, body, 16, 3, 3, 0.3, volume_ratio, volume_factor));
    NeuralOptions network_only;  // the network's equivariance, without the line search after it
    network_only.line_search = false;
    MomentumGnnStepper a(w, network_only), b(w, network_only);
    State s = m.rest_state(), out1, out2;
    flat(s.x) += random_vector(s.x.size(), 5, 0.01);
    flat(s.v) = random_vector(s.v.size(), 6, 0.5);
    a.step(m, s, &out1);
    const Mat3 R = random_rotation(9);
    const Vec3 t(1.0, -2.0, 0.5);
    State r = s;
    for (int i = 0; i < s.x.rows(); ++i) {
      r.x.row(i) = (R * s.x.row(i).transpose() + t).transpose();
      r.v.row(i) = (R * s.v.row(i).transpose()).transpose();
    }
    b.step(m, r, &out2);
    const double moved = (out1.x - (s.x + m.dt() * s.v)).norm();
    ASSERT_GT(moved, 1e-4) << "the network must correct the momentum step";
    double err = 0;
    for (int i = 0; i < s.x.rows(); ++i)
      err = std::max(err, (out2.x.row(i).transpose() - (R * out1.x.row(i).transpose() + t)).norm());
    EXPECT_LT(err, 1e-5 * moved) << "float32 tolerance relative to the correction";
    // A uniform velocity u shifts the step by dt u.
    State u = s;
    const Vec3 du(0.7, 0.1, -0.4);
    u.v.rowwise() += du.transpose();
    MomentumGnnStepper c(w, network_only);
    State out3;
    c.step(m, u, &out3);
    Positions shifted = out1.x;
    shifted.rowwise() += (m.dt() * du).transpose();
    EXPECT_LT((out3.x - shifted).cwiseAbs().maxCoeff(), 1e-5 * moved);
  }
}

// The volume-ratio input: J = 1 at rest; a vertex mirrored through the
// opposite face keeps the six edge lengths (strain 0) and makes J = -1.
TEST(VolumeRatio, SeesTheInversionThatEdgeStrainsCannot) {
  const Model m = cube_model(1, 0.2, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero());
  const MeshGraph g = build_mesh_graph(m);
  ASSERT_FALSE(g.tets.empty());
  ASSERT_EQ(g.edge_tet_offset.size(), g.edges.size() + 1);
  std::vector<double> ratio, strain;
  edge_min_volume_ratio(g, m.rest_positions(), &ratio);
  for (double r : ratio) EXPECT_NEAR(r, 1.0, 1e-12);
  const auto& t = g.tets[0];
  Positions x = m.rest_positions();
  const Vec3 a = x.row(t[0]).transpose(), n = (x.row(t[1]) - x.row(t[0])).transpose().cross((x.row(t[2]) - x.row(t[0])).transpose()).normalized();
  const Vec3 d = x.row(t[3]).transpose();
  x.row(t[3]) = (d - 2 * (d - a).dot(n) * n).transpose();
  EXPECT_NEAR(signed_tet_volume(x, t) / g.tet_rest_volume[0], -1.0, 1e-12);
  edge_min_volume_ratio(g, x, &ratio);
  edge_geometry(g, x, &strain, nullptr);
  int edges_of_tet = 0;
  for (size_t e = 0; e < g.edges.size(); ++e) {
    const auto in = [&](int v) { return std::find(t.begin(), t.end(), v) != t.end(); };
    if (!in(g.edges[e][0]) || !in(g.edges[e][1])) continue;
    ++edges_of_tet;
    EXPECT_NEAR(strain[e], 0.0, 1e-12) << "edge " << e;
    EXPECT_LE(ratio[e], -1.0 + 1e-12) << "edge " << e;
  }
  EXPECT_EQ(edges_of_tet, 6);
  // Only MomentumGNN solids read it.
  EXPECT_THROW(random_weights(NetworkKind::MeshGraphNet, NetworkBody::Solid, 8, 2, 1, 1.0, true), std::invalid_argument);
  NetworkWeights shell = random_weights(NetworkKind::MomentumGnn, NetworkBody::Shell, 8, 2, 1, 1.0);
  shell.edge_features.push_back(kVolumeRatioFeature);
  try {
    validate_layout(shell);
    FAIL() << "a shell network with the volume ratio was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("only momentum-gnn solid networks"), std::string::npos) << e.what();
  }
}

TEST(EdgeVolumeFactor, IsTheTetsAroundAnEdgeOverItsVerticesLumpedVolume) {
  // Two tets on the face (0, 1, 2): apex 3 above (V1 = 1/6), apex 4 below
  // (V2 = 2/6). r_e = sum of V around e / mean of the ends' sum of V / 4.
  Positions X(5, 3);
  X << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -2;
  TetList tets(2, 4);
  tets << 0, 1, 2, 3, 0, 2, 1, 4;
  ModelBuilder b;
  b.add_solid("two", X, tets, {1e5, 0.3, 1000.0});
  b.set_time_step(0.01);
  const MeshGraph g = build_mesh_graph(b.build());
  ASSERT_EQ(g.edge_volume_factor.size(), g.edges.size());
  auto factor = [&](int a, int c) {
    for (size_t e = 0; e < g.edges.size(); ++e)
      if (g.edges[e] == std::array<int, 2>{a, c}) return g.edge_volume_factor[e];
    ADD_FAILURE() << "no edge " << a << "-" << c;
    return 0.0;
  };
  EXPECT_NEAR(factor(0, 1), 4.0, 1e-12);        // (V1 + V2) / ((V1 + V2) / 4)
  EXPECT_NEAR(factor(0, 3), 2.0, 1e-12);        // V1 / (((V1 + V2) / 4 + V1 / 4) / 2)
  EXPECT_NEAR(factor(0, 4), 16.0 / 5.0, 1e-12);  // V2 / (((V1 + V2) / 4 + V2 / 4) / 2)
  // A network that reads it: its log10 is the feature column, the same in both directions.
  const NetworkWeights w = random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 8, 2, 1, 1.0, false, true);
  ASSERT_EQ(w.volume_factor_column(), 3);
  const MatrixF f = MomentumGnnEdgeFeatures(g, w).rest();
  for (size_t e = 0; e < g.edges.size(); ++e)
    for (int d : {0, 1}) EXPECT_FLOAT_EQ(f(2 * e + d, 3), float(std::log10(g.edge_volume_factor[e])));
  EXPECT_THROW(random_weights(NetworkKind::MeshGraphNet, NetworkBody::Solid, 8, 2, 1, 1.0, false, true),
               std::invalid_argument);
  EXPECT_THROW(random_weights(NetworkKind::MomentumGnn, NetworkBody::Shell, 8, 2, 1, 1.0, false, true),
               std::invalid_argument);
}

// The edge features: the rest mesh's columns computed once, a deformation's
// written into its normalized columns on every pass.
TEST(EdgeFeatures, FillWritesEachDeformationIntoItsNormalizedColumnAndKeepsTheRestColumns) {
  for (const NetworkBody body : {NetworkBody::Solid, NetworkBody::Shell}) {
    SCOPED_TRACE(to_string(body));
    const bool solid = body == NetworkBody::Solid;
    const Model m = small_body_model(body);
    const MeshGraph g = build_mesh_graph(m);
    NetworkWeights w = random_weights(NetworkKind::MomentumGnn, body, 8, 2, 1, 1.0, solid, solid);
    for (int c = 0; c < int(w.edge_mean.size()); ++c) {
      w.edge_mean[c] = 0.1f * float(c + 1);
      w.edge_std[c] = 0.5f + float(c);
    }
    w.edge_std[1] = 0.0f;  // a zero std counts as 1
    const MomentumGnnEdgeFeatures features(g, w);
    const size_t E = g.edges.size();
    const std::vector<double> zero(E, 0.0), one(E, 1.0);
    MatrixF f;
    features.fill(zero, zero, zero, one, &f);
    ASSERT_EQ(f.rows(), 2 * long(E));
    ASSERT_EQ(f.cols(), long(w.edge_features.size()));
    EXPECT_EQ(0, std::memcmp(f.data(), features.rest().data(), sizeof(float) * size_t(f.size())))
        << "the undeformed state's features are the rest pass's";
    auto column_of = [&](int k) {
      const Eigen::VectorXd r = random_vector(long(E), unsigned(10 + k), 0.3);
      return std::vector<double>(r.data(), r.data() + r.size());
    };
    const std::vector<double> strain_m = column_of(0), strain_n = column_of(1), dihedral = column_of(2),
                              ratio = column_of(3);
    features.fill(strain_m, strain_n, dihedral, ratio, &f);
    const int vr = w.volume_ratio_column();
    std::vector<int> deformation{1, 2};
    if (!solid) deformation.push_back(3);
    if (vr >= 0) deformation.push_back(vr);
    for (size_t e = 0; e < E; ++e) {
      for (long d : {2 * long(e), 2 * long(e) + 1}) {
        const float s = w.edge_std[1] > 0 ? w.edge_std[1] : 1.0f;
        EXPECT_EQ(f(d, 1), (float(strain_m[e]) - w.edge_mean[1]) / s);
        EXPECT_EQ(f(d, 2), (float(strain_n[e]) - w.edge_mean[2]) / w.edge_std[2]);
        if (!solid) {
          EXPECT_EQ(f(d, 3), (float(dihedral[e]) - w.edge_mean[3]) / w.edge_std[3]);
        }
        if (vr >= 0) {
          EXPECT_EQ(f(d, vr), (float(ratio[e]) - w.edge_mean[vr]) / w.edge_std[vr]);
        }
        EXPECT_EQ(f(d, 0), (float(std::log10(g.rest_length[e])) - w.edge_mean[0]) / w.edge_std[0]);
        for (int c = 0; c < f.cols(); ++c)
          if (std::find(deformation.begin(), deformation.end(), c) == deformation.end())
            EXPECT_EQ(f(d, c), features.rest()(d, c)) << "column " << c << " depends on the rest mesh only";
      }
    }
    EXPECT_NE(f(0, 1), features.rest()(0, 1)) << "a deformation changes the strain column";
  }
}

TEST(DihedralAngle, GradientMatchesFiniteDifferencesAndIsMomentumFree) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const Eigen::VectorXd r = random_vector(12, seed, 1.0);
    Vec3 p[4] = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.3, 0.8, 0.1), Vec3(0.6, -0.7, 0.2)};
    for (int k = 0; k < 4; ++k) p[k] += 0.2 * r.segment<3>(3 * k);
    const Eigen::Matrix<double, 12, 1> g = dihedral_angle_gradient<double>(p[0], p[1], p[2], p[3]);
    ASSERT_GT(g.norm(), 0.0);
    const double h = 1e-7;
    for (int k = 0; k < 12; ++k) {
      Vec3 q[4] = {p[0], p[1], p[2], p[3]}, s[4] = {p[0], p[1], p[2], p[3]};
      q[k / 3][k % 3] += h;
      s[k / 3][k % 3] -= h;
      const double fd = (dihedral_angle<double>(q[0], q[1], q[2], q[3]) -
                         dihedral_angle<double>(s[0], s[1], s[2], s[3])) / (2 * h);
      EXPECT_NEAR(g[k], fd, 1e-6 * g.norm());
    }
    Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
    for (int k = 0; k < 4; ++k) {
      force += g.segment<3>(3 * k);
      torque += p[k].cross(g.segment<3>(3 * k));
    }
    EXPECT_LT(force.norm(), 1e-12 * g.norm());
    EXPECT_LT(torque.norm(), 1e-12 * g.norm());
  }
}

TEST(StretchBasis, SpansAllMomentumConservingImpulses) {
  // Paper appendix A: B (3|V| x |E|, columns grad l_e) has rank 3|V| - 6.
  const Model m = cube_model(2, 0.2, {}, 0.01, Vec3::Zero());
  Positions x = m.rest_positions();
  flat(x) += random_vector(x.size(), 4, 0.01);
  const MeshGraph g = build_mesh_graph(m);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3 * g.nodes, g.edges.size());
  for (size_t e = 0; e < g.edges.size(); ++e) {
    const int a = g.edges[e][0], b = g.edges[e][1];
    const Vec3 d = (x.row(a) - x.row(b)).transpose().normalized();
    B.block<3, 1>(3 * a, e) = d;
    B.block<3, 1>(3 * b, e) = -d;
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(B);
  lu.setThreshold(1e-10);
  EXPECT_EQ(lu.rank(), 3 * g.nodes - 6);
  // Every column conserves momentum: zero force and zero torque.
  for (int e = 0; e < B.cols(); ++e) {
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (int i = 0; i < g.nodes; ++i) {
      f += B.block<3, 1>(3 * i, e);
      t += x.row(i).transpose().cross(B.block<3, 1>(3 * i, e));
    }
    EXPECT_LT(f.norm() + t.norm(), 1e-12);
  }
}

TEST(VelocityProjection, RestoresTargetsWithTheMinimalMassWeightedChange) {
  const int n = 12;
  const Eigen::VectorXd m = (random_vector(n, 1).array() + 1.5).matrix();
  Positions x(n, 3), v(n, 3);
  flat(x) = random_vector(3 * n, 2, 1.0);
  flat(v) = random_vector(3 * n, 3, 2.0);
  MomentumTarget target{Vec3(0.5, -1.0, 2.0), Vec3(-0.3, 0.8, 1.1)};
  Positions projected = v;
  project_velocities(m, x, 0, n, target, &projected);
  const MomentumTarget got = momentum_about_origin(m, x, projected, 0, n);
  EXPECT_LT((got.linear - target.linear).norm(), 1e-12 * target.linear.norm());
  EXPECT_LT((got.angular - target.angular).norm(), 1e-12 * target.angular.norm());
  // Dense reference: minimize 1/2 dv^T M dv subject to C (v + dv) = target.
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(6, 3 * n);
  for (int i = 0; i < n; ++i) {
    C.block<3, 3>(0, 3 * i) = m[i] * Mat3::Identity();
    const Vec3 p = x.row(i).transpose();
    Mat3 X;
    X << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
    C.block<3, 3>(3, 3 * i) = m[i] * X;
  }
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3 * n + 6, 3 * n + 6);
  for (int i = 0; i < n; ++i) K.block<3, 3>(3 * i, 3 * i) = m[i] * Mat3::Identity();
  K.block(0, 3 * n, 3 * n, 6) = C.transpose();
  K.block(3 * n, 0, 6, 3 * n) = C;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(3 * n + 6);
  Eigen::Matrix<double, 6, 1> t6;
  t6 << target.linear, target.angular;
  rhs.tail(6) = t6 - C * flat(v);
  const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
  const Eigen::VectorXd dv = flat(projected) - flat(v);
  ASSERT_GT(dv.norm(), 0.1);
  EXPECT_LT((dv - sol.head(3 * n)).norm(), 1e-10 * dv.norm());
}

}  // namespace
}  // namespace impulse::testing
