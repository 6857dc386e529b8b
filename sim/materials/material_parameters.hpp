#pragma once
// Material parameters (SI units) and their conversion to Lame parameters.

namespace impulse {

/// Volumetric Neo-Hookean solid.
struct SolidMaterial {
  double youngs_modulus = 1e5;  ///< E (Pa)
  double poisson_ratio = 0.4;   ///< nu, in (-1, 0.5)
  double density = 1000.0;      ///< rho (kg/m^3)
};

/// Thin shell: StVK membrane plus discrete-shells bending.
struct ShellMaterial {
  double youngs_modulus = 1e6;  ///< E (Pa)
  double poisson_ratio = 0.3;   ///< nu, in (-1, 0.5)
  double thickness = 1e-3;      ///< h (m)
  double density = 200.0;       ///< rho (kg/m^3); area density is rho * h
  /// Multiplies the bending stiffness D = E h^3 / (12 (1 - nu^2)); 0 disables bending.
  double bending_scale = 1.0;
};

struct LameParameters {
  double mu;      ///< shear modulus (Pa)
  double lambda;  ///< first Lame parameter (Pa)
};

/// 3D Lame parameters: mu = E / (2 (1 + nu)), lambda = E nu / ((1 + nu)(1 - 2 nu)).
inline LameParameters lame_parameters(double E, double nu) {
  return {E / (2.0 * (1.0 + nu)), E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))};
}

/// Plane-stress Lame parameters for membranes: lambda = E nu / (1 - nu^2).
inline LameParameters plane_stress_lame_parameters(double E, double nu) {
  return {E / (2.0 * (1.0 + nu)), E * nu / (1.0 - nu * nu)};
}

/// Flexural rigidity of a plate, D = E h^3 / (12 (1 - nu^2)) (N m).
inline double flexural_rigidity(double E, double nu, double h) {
  return E * h * h * h / (12.0 * (1.0 - nu * nu));
}

}  // namespace impulse
