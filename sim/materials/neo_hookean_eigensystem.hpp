#pragma once
// The analytic eigensystem of the stable Neo-Hookean Hessian d^2 Psi / dF^2
// [Smith, de Goes and Kim 2019, "Analytic Eigensystems for Isotropic
// Distortion Energies"; Kim and Eberle 2022, "Dynamic Deformables", sec. 7],
// used to project it to the nearest positive semi-definite matrix without a
// numerical 9 x 9 eigensolver (which took most of the Armadillo's assembly,
// docs/performance.md "Analytic Neo-Hookean projection").
//
// With Psi = mu/2 (|F|^2 - 3) - mu (J - 1) + lambda'/2 (J - 1)^2 (sim/materials/neo_hookean.hpp),
//   d^2 Psi / dF^2 = mu I + lambda' g g^T + s H_J,   g = dJ/dF,  s = lambda' (J - 1) - mu,
// and, for F = U diag(sigma) V^T with U, V rotations (the rotation-variant SVD:
// a reflection is carried by the sign of sigma_3), perturbations
// dF = U M V^T diagonalize it:
//   twist  M = (e_i e_j^T - e_j e_i^T) / sqrt 2:  eigenvalue mu + s sigma_k,
//   flip   M = (e_i e_j^T + e_j e_i^T) / sqrt 2:  eigenvalue mu - s sigma_k,
// for the pairs (i, j) with k the third index (H_J has eigenvalues +sigma_k and
// -sigma_k there, and g has no component there), and on the three scalings
// M = diag(w), the 3 x 3 matrix
//   A = mu I + lambda' q q^T + s [[0, s3, s2], [s3, 0, s1], [s2, s1, 0]],
//   q = dJ/dsigma = (s2 s3, s1 s3, s1 s2),
// whose eigenvectors are the w. (Derivation: det(diag(sigma) + M) to second
// order is sum over pairs of sigma_k (M_ii M_jj - M_ij M_ji).)
#include <Eigen/Core>

#include "sim/types.hpp"

namespace impulse {

/// The nine eigenvalues of the stable Neo-Hookean d^2 Psi / dF^2 at F and their
/// unit eigenvectors on column-major vec(F) (column k of `vectors` belongs to values[k]).
struct NeoHookeanEigensystem {
  Eigen::Matrix<double, 9, 1> values;
  Eigen::Matrix<double, 9, 9> vectors;
};

NeoHookeanEigensystem neo_hookean_eigensystem(const Mat3& F, double mu, double lambda_shifted);

/// H (= d^2 Psi / dF^2 at F) with its negative eigenvalues clamped to zero: H
/// itself where none is negative, else H - sum over negative k of
/// values[k] v_k v_k^T. Equal to the numerical projection (sim/spd_projection.hpp)
/// up to rounding.
Eigen::Matrix<double, 9, 9> project_neo_hookean_hessian(const Mat3& F, double mu, double lambda_shifted,
                                                        const Eigen::Matrix<double, 9, 9>& H);

}  // namespace impulse
