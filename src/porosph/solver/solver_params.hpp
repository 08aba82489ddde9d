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
  /// numerics.scheme. Legacy here so that a SolverParams built by hand keeps the variant its
  /// fields name; the case loader's default is production.
  SchemeKind scheme = SchemeKind::legacy;
  PressureGradientKind pressure_gradient = PressureGradientKind::symmetric;
  PpeOperatorKind ppe_operator = PpeOperatorKind::consistent;
  PpeSourceKind ppe_source = PpeSourceKind::density;
  Real ppe_mixed_weight = 0.5;
  PpeSolverKind ppe_solver = PpeSolverKind::cg_jacobi;
  PpeReferenceKind ppe_reference = PpeReferenceKind::none;
  /// numerics.ppe.hydrostatic_split: the projection solves for p' = p - p_h, p_h the
  /// hydrostatic field of the gravity components along the non-periodic axes with its zero at
  /// y = hydrostatic_level; those components and grad p_h cancel exactly and leave the
  /// predictor (docs/decisions/0007-hydrostatic-split.md).
  bool hydrostatic_split = false;
  Real hydrostatic_level = 0.0;  ///< [m], the top of the water at t = 0 (app/simulation.cpp)
  /// numerics.ppe.split_level: local replaces hydrostatic_level by the water's level eta(x)
  /// of each step, so that p_h = rho0 |g| (eta(x) - y) and the predictor keeps -|g| eta'(x).
  SplitLevelKind split_level = SplitLevelKind::initial;
  /// numerics.ppe.split_layer * dx [m]: the depth below the local level over which the split
  /// fades in (solver/surface_level.hpp split_depth); 0: the split reaches the level.
  Real split_layer = 0;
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

  /// The gravity that the hydrostatic split takes out of the predictor (zero without it): the
  /// components along the non-periodic axes (a periodic axis cannot carry a linear pressure).
  [[nodiscard]] VecD split_gravity() const {
    return hydrostatic_split ? nonperiodic_gravity() : VecD{};
  }
  /// The components of gravity along the non-periodic axes (those that a pressure field can
  /// balance: a periodic axis cannot carry a linear pressure).
  [[nodiscard]] VecD nonperiodic_gravity() const {
    VecD g{};
    for (int k = 0; k < 2; ++k)
      if (!periodicity.periodic[static_cast<std::size_t>(k)]) g[k] = gravity[k];
    return g;
  }
  /// p_h(r) = rho0 g_s . (r - r_level), r_level = (0, hydrostatic_level) [Pa].
  [[nodiscard]] Real hydrostatic_pressure(const VecD& r) const {
    const VecD gs = split_gravity();
    return rho0 * (gs[0] * r[0] + gs[1] * (r[1] - hydrostatic_level));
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
