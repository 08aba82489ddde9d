#pragma once
// Damping (relaxation) zone of a periodic channel (METHOD.md §5, Wu et al. 2020 §3.3.4,
// docs/decisions/0005-damping-zone.md): in x_min <= x <= x_max the fluid velocity relaxes toward
// a target inflow profile,
//   du/dt = (u_target(y) - u) s(x) / tau,  dv/dt = -v s(x) / tau,
// integrated exactly over a step (u <- u_t + (u - u_t) exp(-s dt / tau)), with the ramp
//   s(x) = (1 - cos(pi xi)) / 2,  xi = (x - x_min) / (x_max - x_min),
// rising smoothly (C1 at x_min) from 0 to 1 across the zone. The zone drives the current: it is
// the only source of momentum of a periodic flume whose body force has no x component.

#include <cstddef>

#include "porosph/core/types.hpp"
#include "porosph/neighbors/periodicity.hpp"
#include "porosph/particles/particle_store.hpp"

namespace porosph {

enum class InflowProfileKind {
  uniform,    ///< u_t = U0
  log_law,    ///< rough-bed log law, u_t = U0 ln(z / z0) / (ln(D / z0) - 1), z0 = ks / 30
  power_law,  ///< u_t = U0 (1 + p) (z / D)^p (p = 1/7: the 1/7 power law)
};

struct DampingZoneParams {
  bool enabled = false;
  Real x_min = 0;     ///< [m]
  Real x_max = 0;     ///< [m], > x_min
  Real velocity = 0;  ///< U0, the depth-averaged target velocity [m/s]
  InflowProfileKind profile = InflowProfileKind::uniform;
  Real tau = 0.1;        ///< relaxation time [s]
  Real bed = 0;          ///< bed elevation y_b; z = y - y_b [m]
  Real depth = 0;        ///< water depth D of the target profile [m] (log_law, power_law)
  Real roughness = 0.001;  ///< Nikuradse roughness ks [m] (log_law)
  Real exponent = 1.0 / 7.0;  ///< p (power_law)
  Real drive_time = 0;        ///< T of the discharge drive [s]; 0: no drive
  Real drive_max = 1.0;       ///< largest |f| of the discharge drive [m/s^2]
  /// The proportional term reads the mass-weighted mean U of all the water (the channel's
  /// momentum, on which f acts) instead of the inflow; the integral always reads the inflow.
  bool drive_on_channel = false;
};

/// s(x) in [0, 1]: 0 outside the zone.
[[nodiscard]] Real damping_ramp(const DampingZoneParams& z, Real x);

/// u_t(y): 0 below the bed, the value at z = D above the nominal surface, never negative.
/// Its mean over 0 <= z <= D is U0 for every profile.
[[nodiscard]] Real target_velocity(const DampingZoneParams& z, Real y);

/// Psi_t(y) = integral of u_t from the bed to y: the stream function of the target profile
/// (closed forms; 0 at and below the bed), so that u_t = dPsi_t/dy.
[[nodiscard]] Real target_stream_function(const DampingZoneParams& z, Real y);

/// The velocity u of a fluid particle at x relaxed over a step dt (unchanged outside the zone).
[[nodiscard]] VecD relaxed_velocity(const DampingZoneParams& z, const VecD& x, const VecD& u,
                                    Real dt);

/// Relaxes the velocity of the fluid particles inside the zone over a step dt.
void apply_damping_zone(const DampingZoneParams& z, ParticleStore& ps, Real dt);

/// The inflow as it leaves the zone: fluid particles in the strip x_max <= x < x_max + width
/// (wrapped across the periodic seam).
struct InflowSample {
  Real u_mean = 0;  ///< mass-weighted mean U of the strip, the depth-averaged velocity [m/s]
  Real u_rms_deviation = 0;  ///< sqrt(mass-weighted mean of (U - u_t(y))^2) [m/s]
  std::size_t count = 0;     ///< particles in the strip
};

/// Discharge drive of a periodic flume (docs/decisions/0008-discharge-drive.md): a body force f
/// along x, the same on all the water, that holds the inflow leaving the zone at U0 against the
/// channel's losses (bed friction, the block's drag, numerical dissipation), as the pump of a
/// laboratory flume holds its discharge. A PI law on e = U0 - U_in:
///   f = (2/T) e_p + (1/T^2) int e dt,
/// critically damped with time scale T for a channel whose mean velocity obeys dU/dt = f - loss;
/// in a steady state the integral holds f = loss and U_in = U0. e_p is e, or with
/// drive_on_channel U0 - U_ch, U_ch the mass-weighted mean U of all the water: a long wave
/// (seiche) whose velocity node sits at the zone moves U_ch but hardly U_in, so only then does
/// the proportional term damp it. |f| <= drive_max; while f is held at the limit the integral
/// grows only if that brings f back (conditional integration, no wind-up).
struct DischargeDrive {
  Real force = 0;     ///< f, acting on the next step [m/s^2]
  Real integral = 0;  ///< int e dt [m]

  /// Takes one step's measured inflow U_in and channel mean U_ch over a step dt (no-op without
  /// drive_time). U_ch is read only with drive_on_channel.
  void update(const DampingZoneParams& z, Real u_in, Real u_channel, Real dt);
  /// The same with U_ch = U_in.
  void update(const DampingZoneParams& z, Real u_in, Real dt) { update(z, u_in, u_in, dt); }
};

[[nodiscard]] InflowSample sample_inflow(const DampingZoneParams& z, const ParticleStore& ps,
                                         const Periodicity& per, Real width);

/// U_ch: the mass-weighted mean U of the fluid particles (0 without any).
[[nodiscard]] Real channel_mean_velocity(const ParticleStore& ps);

}  // namespace porosph
