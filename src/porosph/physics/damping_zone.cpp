#include "porosph/physics/damping_zone.hpp"

#include <algorithm>
#include <cmath>

#include "porosph/operators/sph_operators.hpp"

namespace porosph {

Real damping_ramp(const DampingZoneParams& z, Real x) {
  if (!(x >= z.x_min && x <= z.x_max)) return 0.0;
  const Real xi = (x - z.x_min) / (z.x_max - z.x_min);
  return 0.5 * (1.0 - std::cos(kPi * xi));
}

Real target_velocity(const DampingZoneParams& z, Real y) {
  if (z.profile == InflowProfileKind::uniform) return z.velocity;
  const Real h = y - z.bed;
  if (h <= 0) return 0.0;
  const Real zz = std::min(h, z.depth);
  if (z.profile == InflowProfileKind::power_law)
    return z.velocity * (1.0 + z.exponent) * std::pow(zz / z.depth, z.exponent);
  // Log law with u* / kappa = U0 / (ln(D / z0) - 1): the integral of ln(z / z0) over [0, D] is
  // D (ln(D / z0) - 1), so the depth average is U0 (the profile is < 0 only for z < z0).
  const Real z0 = z.roughness / 30.0;
  return std::max(0.0, z.velocity * std::log(zz / z0) / (std::log(z.depth / z0) - 1.0));
}

Real target_stream_function(const DampingZoneParams& z, Real y) {
  const Real h = y - z.bed;
  if (h <= 0) return 0.0;
  if (z.profile == InflowProfileKind::uniform) return z.velocity * h;
  const Real zz = std::min(h, z.depth);
  const Real above = target_velocity(z, z.bed + z.depth) * (h - zz);  // u_t constant above D
  if (z.profile == InflowProfileKind::power_law)
    return z.velocity * z.depth * std::pow(zz / z.depth, 1.0 + z.exponent) + above;
  // Log law: int_z0^z ln(s / z0) ds = z ln(z / z0) - z + z0 (u_t = 0 below z0).
  const Real z0 = z.roughness / 30.0;
  if (zz <= z0) return above;
  const Real c = z.velocity / (std::log(z.depth / z0) - 1.0);
  return c * (zz * std::log(zz / z0) - zz + z0) + above;
}

VecD relaxed_velocity(const DampingZoneParams& z, const VecD& x, const VecD& u, Real dt) {
  if (!z.enabled) return u;
  const Real s = damping_ramp(z, x[0]);
  if (s <= 0) return u;
  const Real keep = std::exp(-s * dt / z.tau);
  const Real ut = target_velocity(z, x[1]);
  return VecD{{ut + (u[0] - ut) * keep, u[1] * keep}};
}

void apply_damping_zone(const DampingZoneParams& z, ParticleStore& ps, Real dt) {
  if (!z.enabled) return;
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] == ParticleKind::fluid) ps.u[i] = relaxed_velocity(z, ps.r[i], ps.u[i], dt);
  });
}

void DischargeDrive::update(const DampingZoneParams& z, Real u_in, Real u_channel, Real dt) {
  if (!(z.drive_time > 0)) return;
  const Real T = z.drive_time;
  const Real e = z.velocity - u_in;
  const Real e_p = z.drive_on_channel ? z.velocity - u_channel : e;
  const Real trial = integral + e * dt;
  const Real f = (2.0 / T) * e_p + trial / (T * T);
  if (std::abs(f) <= z.drive_max) {
    integral = trial;
    force = f;
    return;
  }
  force = std::copysign(z.drive_max, f);
  // Held at the limit: integrate only where that moves f back toward the band.
  if (e * f < 0) integral = trial;
}

Real channel_mean_velocity(const ParticleStore& ps) {
  Real m = 0, mu = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    m += ps.m[i];
    mu += ps.m[i] * ps.u[i][0];
  }
  return m > 0 ? mu / m : 0.0;
}

InflowSample sample_inflow(const DampingZoneParams& z, const ParticleStore& ps,
                           const Periodicity& per, Real width) {
  InflowSample out;
  if (!z.enabled) return out;
  Real vol = 0, su = 0, sd = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    // Distance downstream of x_max, across the seam of a periodic x axis.
    Real d = ps.r[i][0] - z.x_max;
    if (per.periodic[0]) d -= per.length(0) * std::floor(d / per.length(0));
    if (!(d >= 0 && d < width)) continue;
    const Real v = ps.m[i];  // equal masses in clear water: mass weights are volume weights
    const Real dev = ps.u[i][0] - target_velocity(z, ps.r[i][1]);
    vol += v;
    su += v * ps.u[i][0];
    sd += v * dev * dev;
    ++out.count;
  }
  if (vol > 0) {
    out.u_mean = su / vol;
    out.u_rms_deviation = std::sqrt(sd / vol);
  }
  return out;
}

}  // namespace porosph
