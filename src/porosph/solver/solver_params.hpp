#pragma once
// SolverParams: the immutable numerical parameters of a run, built once by app/ from a CaseSpec
// and passed by const& to the numerics. No YAML, no defaults hidden here.

#include <algorithm>
#include <cmath>
#include <vector>

#include "porosph/core/options.hpp"
#include "porosph/kernels/kernel.hpp"
#include "porosph/neighbors/periodicity.hpp"
#include "porosph/physics/damping_zone.hpp"
#include "porosph/physics/porous.hpp"

namespace porosph {

struct SolverParams {
  Real rho0 = 1000.0;          ///< reference density of water [kg/m^3]
  Real nu = 1.0e-6;            ///< kinematic viscosity [m^2/s]
  TurbulenceKind turbulence = TurbulenceKind::laminar;
  Real smagorinsky_cs = 0.12;  ///< Cs [-]
  VecD gravity{};              ///< body acceleration, slope already applied [m/s^2]
  Real dx = 0.0;               ///< initial particle spacing [m]
  Real h = 0.0;                ///< smoothing length [m]
  KernelKind kernel = KernelKind::cubic_spline;
  HScalingKind h_scaling = HScalingKind::none;  ///< numerics.h_scaling
  Real cfl = 0.2;
  Real dt_max = 1.0e-3;        ///< [s]
  Real dt_min = 1.0e-9;        ///< [s]
  Real free_surface_threshold = 0.9;
  SchemeKind scheme = SchemeKind::production;  ///< numerics.scheme
  PpeSolverKind ppe_solver = PpeSolverKind::amg_pcg;
  Real ppe_tolerance = 1.0e-6;
  int ppe_max_iterations = 2000;
  Real damping_duration = 0.0;   ///< initial velocity damping acts while t < this [s]
  Real damping_timescale = 0.02; ///< [s]
  bool shifting = false;
  Real shifting_coefficient = 2.0;
  Periodicity periodicity;
  std::vector<PorousZone> porous_zones;  ///< resistance parameters and outline per zone id
  PorosityFieldParams porosity_field;    ///< interface width and periodic axes of n(x)
  DampingZoneParams damping_zone;        ///< flow.damping_zone (disabled when absent)

  /// The components of gravity along the non-periodic axes (those that a pressure field can
  /// balance: a periodic axis cannot carry a linear pressure).
  [[nodiscard]] VecD nonperiodic_gravity() const {
    VecD g{};
    for (int k = 0; k < 2; ++k)
      if (!periodicity.periodic[static_cast<std::size_t>(k)]) g[k] = gravity[k];
    return g;
  }
  /// The largest smoothing-length factor of the run: 1, or with h_scaling porosity
  /// (lowest zone porosity)^-1/2. The neighbour search reaches support times this.
  [[nodiscard]] Real max_h_scale() const {
    if (h_scaling != HScalingKind::porosity) return 1.0;
    Real n_min = 1.0;
    for (const PorousZone& z : porous_zones) n_min = std::min(n_min, z.porosity);
    return 1.0 / std::sqrt(n_min);
  }
  [[nodiscard]] Real eta2() const { return 0.01 * h * h; }  ///< (0.1 h)^2, paper eq. 5-6
  [[nodiscard]] Kernel make_kernel() const {
    if (kernel == KernelKind::wendland_c2) return WendlandC2(h);
    return CubicSpline(h);
  }
};

}  // namespace porosph
