// Porous zones (issue 3, docs/porous.md): the pore-velocity formulation against analytic flows.
//
//  - Darcy-Forchheimer column (METHOD.md §7): a fully porous periodic box under a body force g_x
//    reaches the steady pore velocity v = (-a + sqrt(a^2 + 4 b g_x)) / (2 b), a = nu n / Kp,
//    b = Cf n^2 / sqrt(Kp), within 1 %, linear-dominated, quadratic-dominated and mixed.
//  - Brinkman channel: plates at y = 0, H, porous everywhere, body force G: the pore-velocity
//    profile within 3 % (relative L2) of Guo & Zhao (2002) as tabulated in
//    shared/validation/analytical (eps = 1, nu_e = nu; the table is checked against its closed
//    form, which is then evaluated at the particles). Our steady pore-velocity equation
//    0 = G + nu v'' - (nu n / Kp) v is that table's with K = Kp / n, so Kp = n Da H^2 and
//    v / (G H^2 / nu) is the table's column (docs/porous.md §7).
//  - Hydrostatic tank with a porous layer on its bed: at rest, with p = rho0 g (H - y) inside the
//    layer (not n rho0 g (H - y)): slope and level within 3 %.
//  - Still water around a porous block with vertical faces on the bed: at rest (max speed under
//    1 % of sqrt(g H) over 0.2 s) and no particle inside the water flagged as free surface.
//
// These tests run the production scheme (docs/decisions/0010-production-scheme.md), no scheme
// keys, with water's viscosity (nu = 1e-6).
//
// Porosity 0.64 (lattice spacing dx / 0.8 = 1.25 dx inside the zone) tiles the periodic boxes
// exactly; the tank uses the Liu et al. (1999) rock, n = 0.49, d50 = 15.9 mm (wu2020 closure).

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "../test_support_sim.hpp"
#include "porosph/app/simulation.hpp"
#include "porosph/core/error.hpp"

namespace porosph {
namespace {

/// A channel periodic along x over `lx`, water from y = 0 to y = h between two wall plates 3 dx
/// thick, driven by the body force g along x, with a porous zone (direct closure, no
/// Forchheimer term) from the underside of the bottom plate up to y = porous_top.
struct PlateChannel {
  std::string name;
  Real dx, lx, h, g, nu, n, kp;
  Real porous_top;
  std::string numerics_extra;  ///< more keys of the numerics map, each after ", "
};

std::string plate_channel_case(const PlateChannel& c) {
  const Real wall = 3 * c.dx;
  return fmt::format(
      R"(
name: {name}
domain: {{min: [0, {ylo}], max: [{lx}, {yhi}], periodic: [true, false]}}
physics: {{gravity: [{g}, 0], density: 1000, viscosity: {nu}}}
numerics: {{dx: {dx}, dt_max: 1.0e-2{extra}}}
fluid:
  - box: {{min: [0, 0], max: [{lx}, {h}]}}
walls:
  - box: {{min: [0, {wlo}], max: [{lx}, 0]}}
  - box: {{min: [0, {h}], max: [{lx}, {whi}]}}
porous:
  - box: {{min: [0, {wlo}], max: [{lx}, {top}]}}
    porosity: {n}
    closure: direct
    kp: {kp}
    cf: 0
time: {{end: 1.0}}
)",
      fmt::arg("name", c.name), fmt::arg("ylo", -wall - c.dx), fmt::arg("yhi", c.h + wall + c.dx),
      fmt::arg("lx", c.lx), fmt::arg("g", c.g), fmt::arg("nu", c.nu), fmt::arg("dx", c.dx),
      fmt::arg("extra", c.numerics_extra), fmt::arg("h", c.h), fmt::arg("wlo", -wall),
      fmt::arg("whi", c.h + wall), fmt::arg("top", c.porous_top), fmt::arg("n", c.n),
      fmt::arg("kp", c.kp));
}

/// The kernel number density rho* / (n(x_i) rho0) of the fluid particles in an interface band
/// |y - level| < dx, against n / dx^2 (docs/porous.md §6): its extremes over every sample.
struct BandDensity {
  Real min = 1e30, max = 0;
  std::size_t samples = 0;

  void sample(const ParticleStore& ps, Real level, Real dx, Real rho0) {
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (ps.kind[i] != ParticleKind::fluid || std::abs(ps.r[i][1] - level) >= dx) continue;
      const Real ratio = ps.rho[i] / (ps.n[i] * rho0);
      min = std::min(min, ratio), max = std::max(max, ratio);
      ++samples;
    }
  }
};

// ---------------------------------------------------------------------------------------------
// Darcy-Forchheimer column

struct ColumnParam {
  std::string name;
  Real kp, cf, gx, t_end;
};

class DarcyForchheimerColumn : public ::testing::TestWithParam<ColumnParam> {};

TEST_P(DarcyForchheimerColumn, ReachesAnalyticPoreVelocity) {
  const ColumnParam& c = GetParam();
  constexpr Real kN = 0.64, kNu = 1.0e-6;
  const CaseSpec spec = test::case_from_yaml(fmt::format(R"(
name: darcy_forchheimer_column
domain: {{min: [0, 0], max: [0.1, 0.1], periodic: [true, true]}}
physics: {{gravity: [{}, 0], density: 1000, viscosity: {}}}
numerics: {{dx: 0.01, dt_max: 2.0e-3}}
fluid:
  - box: {{min: [0, 0], max: [0.1, 0.1]}}
porous:
  - box: {{min: [0, 0], max: [0.1, 0.1]}}
    porosity: {}
    closure: direct
    kp: {}
    cf: {}
time: {{end: 1.0}}
)",
                                                         c.gx, kNu, kN, c.kp, c.cf));
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  Simulation sim(spec);
  const auto& ps = sim.particles();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ASSERT_DOUBLE_EQ(ps.n[i], kN) << "the periodic zone has no interface";
    ASSERT_EQ(ps.zone[i], 0);
  }
  test::run_until(sim, c.t_end);
  const Real a = kNu * kN / c.kp, b = c.cf * kN * kN / std::sqrt(c.kp);
  const Real v_exact = (-a + std::sqrt(a * a + 4.0 * b * c.gx)) / (2.0 * b);
  Real v_mean = 0, v_y = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    v_mean += ps.u[i][0];
    v_y = std::max(v_y, std::abs(ps.u[i][1]));
  }
  v_mean /= static_cast<Real>(ps.size());
  // Which term dominates, as the parameter names say.
  const Real linear_share = a * v_exact / c.gx;
  if (c.name == "linear") {
    EXPECT_GT(linear_share, 0.9);
  } else if (c.name == "quadratic") {
    EXPECT_LT(linear_share, 0.1);
  } else {
    EXPECT_NEAR(linear_share, 0.5, 0.2);
  }
  fmt::print("{}: v = {:.6e} m/s, analytic {:.6e} m/s, error {:.3e}\n", c.name, v_mean, v_exact,
             (v_mean - v_exact) / v_exact);
  EXPECT_NEAR(v_mean, v_exact, 0.01 * v_exact) << "a = " << a << " 1/s, b = " << b << " 1/m";
  EXPECT_LT(v_y, 0.01 * v_exact);
}

INSTANTIATE_TEST_SUITE_P(Regimes, DarcyForchheimerColumn,
                         ::testing::Values(ColumnParam{"linear", 1.0e-8, 0.01, 0.64, 0.3},
                                           ColumnParam{"quadratic", 1.0e-6, 0.5, 8.0, 0.3},
                                           ColumnParam{"mixed", 1.0e-7, 0.1, 0.64, 0.5}),
                         [](const ::testing::TestParamInfo<ColumnParam>& p) {
                           return p.param.name;
                         });

// ---------------------------------------------------------------------------------------------
// Brinkman channel

struct BrinkmanParam {
  std::string name;
  Real da;
  std::size_t column;  ///< in brinkman_channel_profiles.csv
  Real dx;
};

class BrinkmanChannel : public ::testing::TestWithParam<BrinkmanParam> {};

TEST_P(BrinkmanChannel, ProfileMatchesGuoZhao2002) {
  const BrinkmanParam& c = GetParam();
  const auto table =
      test::read_csv(test::shared_path("validation/analytical/brinkman_channel_profiles.csv"));
  ASSERT_GT(table.size(), 10u) << "reference table missing";
  constexpr Real kH = 1.0e-3, kNu = 1.0e-6, kG = 1.0e-4, kN = 0.64;
  const Real kp = kN * c.da * kH * kH;
  const Real dx = c.dx;
  const CaseSpec spec = test::case_from_yaml(
      plate_channel_case({"brinkman_channel", dx, 12 * dx, kH, kG, kNu, kN, kp, kH + 3 * dx, ""}));
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  // The table's spacing (0.05 H) is coarser than the wall layer (sqrt(Da) H ~ 0.03 H at
  // Da = 0.001): interpolating it linearly at the particles errs by up to 40 % of the plateau
  // there. So the particles are compared with the closed form of the table's README,
  // u / (G H^2 / nu) = Da (1 - cosh(r (y/H - 1/2)) / cosh(r / 2)), r = 1 / sqrt(Da), once it
  // has been checked to reproduce every row of the table.
  const Real r_bl = 1.0 / std::sqrt(c.da);
  auto closed_form = [&](Real eta) {
    return c.da * (1.0 - std::cosh(r_bl * (eta - 0.5)) / std::cosh(0.5 * r_bl));
  };
  for (const auto& row : table)
    ASSERT_NEAR(closed_form(row[0]), row[c.column], 1e-9) << "y/H = " << row[0];
  Simulation sim(spec);
  // Time scale of the start-up: 1 / (nu / K + nu pi^2 / H^2); seven of them (e^-7 ~ 0.1 %).
  const Real rate = kNu / (c.da * kH * kH) + kNu * kPi * kPi / (kH * kH);
  test::run_until(sim, 7.0 / rate);
  const auto& ps = sim.particles();
  const Real u_scale = kG * kH * kH / kNu;
  Real err2 = 0, ref2 = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    EXPECT_DOUBLE_EQ(ps.n[i], kN);
    const Real u_ref = u_scale * closed_form(ps.r[i][1] / kH);
    err2 += std::pow(ps.u[i][0] - u_ref, 2) + std::pow(ps.u[i][1], 2);
    ref2 += u_ref * u_ref;
  }
  fmt::print("Brinkman Da = {}: relative L2 error {:.4f}\n", c.da, std::sqrt(err2 / ref2));
  EXPECT_LT(std::sqrt(err2 / ref2), 0.03) << "Da = " << c.da;
}

INSTANTIATE_TEST_SUITE_P(Darcy, BrinkmanChannel,
                         ::testing::Values(BrinkmanParam{"Da0p01", 0.01, 2, 5.0e-5},
                                           BrinkmanParam{"Da0p001", 0.001, 3, 2.5e-5}),
                         [](const ::testing::TestParamInfo<BrinkmanParam>& p) {
                           return p.param.name;
                         });

// ---------------------------------------------------------------------------------------------
// Two-layer channel: clear water over a porous bed (docs/porous.md §6)

/// Porosity of the ramp model across a horizontal interface at y = h_b (bed below), half-width
/// dx: n = 1 + (n_w - 1) t, t = clamp((dx - d) / (2 dx), 0, 1), d = y - h_b (the signed distance
/// of physics/porous, written out independently here).
Real ramp_porosity(Real y, Real h_b, Real dx, Real n_w) {
  const Real t = std::clamp((dx - (y - h_b)) / (2.0 * dx), 0.0, 1.0);
  return 1.0 + (n_w - 1.0) * t;
}

/// Steady pore velocity of the ramp model 0 = G + (nu / n) (n v')' - a(y) v, a = nu n / Kp where
/// t > 0 (the drag zone), v(0) = v(H) = 0, by second-order finite volumes on `cells` cells (flux
/// n v' at the faces) and the Thomas algorithm. Returns v at the nodes y_k = k H / cells.
std::vector<Real> two_layer_reference(Real H, Real h_b, Real dx, Real n_w, Real kp, Real nu, Real G,
                                      std::size_t cells) {
  const Real d = H / static_cast<Real>(cells);
  const std::size_t m = cells - 1;  // interior nodes 1 .. cells-1
  std::vector<Real> lo(m), di(m), up(m), rhs(m, -G);
  for (std::size_t k = 0; k < m; ++k) {
    const Real y = static_cast<Real>(k + 1) * d;
    const Real n = ramp_porosity(y, h_b, dx, n_w);
    const Real nw = ramp_porosity(y - 0.5 * d, h_b, dx, n_w);
    const Real ne = ramp_porosity(y + 0.5 * d, h_b, dx, n_w);
    const Real a = y < h_b + dx ? nu * n / kp : 0.0;
    const Real c = nu / (n * d * d);
    lo[k] = c * nw;
    up[k] = c * ne;
    di[k] = -c * (nw + ne) - a;
  }
  for (std::size_t k = 1; k < m; ++k) {  // forward elimination
    const Real w = lo[k] / di[k - 1];
    di[k] -= w * up[k - 1];
    rhs[k] -= w * rhs[k - 1];
  }
  std::vector<Real> v(cells + 1, 0.0);
  for (std::size_t k = m; k-- > 0;)
    v[k + 1] = (rhs[k] - (k + 1 < m ? up[k] * v[k + 2] : 0.0)) / di[k];
  return v;
}

/// The sharp-interface limit of the same model (docs/porous.md §6): v continuous and n dv/dy
/// continuous at y = h_b; bed v = G/a + A cosh(k y) + B sinh(k y), k = sqrt(n_w / Kp); clear
/// v = -G y^2 / (2 nu) + C y + E.
Real two_layer_sharp(Real y, Real H, Real h_b, Real n_w, Real kp, Real nu, Real G) {
  const Real a = nu * n_w / kp, k = std::sqrt(n_w / kp), vd = G / a;
  const Real A = -vd;
  // Unknowns B, C, E: v_bed(h) = v_clear(h); n_w v_bed'(h) = v_clear'(h); v_clear(H) = 0.
  const Real ch = std::cosh(k * h_b), sh = std::sinh(k * h_b);
  // Eliminate E = G H^2 / (2 nu) - C H; then
  //   B sh - C (h - H) = -G h^2/(2 nu) + G H^2/(2 nu) - vd - A ch
  //   n_w k B ch - C = -G h / nu - n_w k A sh
  const Real r1 = G * (H * H - h_b * h_b) / (2.0 * nu) - vd - A * ch;
  const Real r2 = -G * h_b / nu - n_w * k * A * sh;
  const Real a11 = sh, a12 = -(h_b - H), a21 = n_w * k * ch, a22 = -1.0;
  const Real det = a11 * a22 - a12 * a21;
  const Real B = (r1 * a22 - a12 * r2) / det, C = (a11 * r2 - a21 * r1) / det;
  const Real E = G * H * H / (2.0 * nu) - C * H;
  if (y <= h_b) return vd + A * std::cosh(k * y) + B * std::sinh(k * y);
  return -G * y * y / (2.0 * nu) + C * y + E;
}

TEST(TwoLayerChannel, ProfileMatchesRampModelAndInterfaceKeepsNumberDensity) {
  // Plates at y = 0 and H = 1 mm, porous bed 0 < y < h_b = 0.5 mm (n = 0.64: 8 rows of
  // 1.25 dx, 12 columns over the 15 dx period, tiling exactly), clear water above (10 rows),
  // body force G along x. Brinkman depth of the bed sqrt(Kp / n) = 0.1 H = 2 dx. The production
  // scheme, no scheme keys.
  constexpr Real kH = 1.0e-3, kHb = 0.5e-3, kNu = 1.0e-6, kG = 1.0e-4, kN = 0.64, kDx = 5.0e-5;
  constexpr Real kKp = kN * 1.0e-8;
  const CaseSpec spec = test::case_from_yaml(
      plate_channel_case({"two_layer_channel", kDx, 15 * kDx, kH, kG, kNu, kN, kKp, kHb, ""}));
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  constexpr std::size_t kCells = 20000;
  const std::vector<Real> ref = two_layer_reference(kH, kHb, kDx, kN, kKp, kNu, kG, kCells);
  auto v_ref = [&](Real y) {  // linear interpolation on the fine grid
    const Real s = std::clamp(y / kH, 0.0, 1.0) * static_cast<Real>(kCells);
    const auto k = std::min(static_cast<std::size_t>(s), kCells - 1);
    return ref[k] + (s - static_cast<Real>(k)) * (ref[k + 1] - ref[k]);
  };
  // The reference against the sharp-interface limit (how much the 2 dx ramp matters).
  Real d2 = 0, s2 = 0;
  for (std::size_t k = 0; k <= kCells; ++k) {
    const Real y = kH * static_cast<Real>(k) / static_cast<Real>(kCells);
    d2 += std::pow(ref[k] - two_layer_sharp(y, kH, kHb, kN, kKp, kNu, kG), 2);
    s2 += ref[k] * ref[k];
  }
  fmt::print("two-layer: ramp model vs sharp interface, relative L2 {:.4f}\n", std::sqrt(d2 / s2));
  // The finite-volume reference converges: half the cells changes it by far less than 5 %.
  const std::vector<Real> coarse = two_layer_reference(kH, kHb, kDx, kN, kKp, kNu, kG, kCells / 2);
  for (std::size_t k = 0; k <= kCells / 2; ++k)
    ASSERT_NEAR(coarse[k], ref[2 * k], 1e-3 * ref[kCells / 2]);

  Simulation sim(spec);
  const auto& ps = sim.particles();
  // Start-up time scale of the clear layer between the plate and the bed (a nearly no-slip
  // wall at the Brinkman depth): (H - h_b + sqrt(Kp/n))^2 / (pi^2 nu) ~ 0.036 s; run five (e^-5 < 1
  // %).
  const Real tau = std::pow(kH - kHb + std::sqrt(kKp / kN), 2) / (kPi * kPi * kNu);
  // Number density in the interface band |y - h_b| < dx: the kernel sum sum_j W_ij = rho* / m
  // of each fluid particle there against n(x_i) / dx^2, i.e. rho* / (n(x_i) rho0), every step.
  BandDensity band;
  test::run_until(sim, 5.0 * tau,
                  [&](const Simulation&, const StepStats&) { band.sample(ps, kHb, kDx, 1000.0); });
  Real err2 = 0, ref2 = 0, err2_sharp = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    const Real y = ps.r[i][1];
    // n is evaluated at the predicted positions r* of the last step, r differs by ~dt u.
    EXPECT_NEAR(ps.n[i], ramp_porosity(y, kHb, kDx, kN), 1e-6) << "y = " << y;
    const Real u_ref = v_ref(y);
    err2 += std::pow(ps.u[i][0] - u_ref, 2) + std::pow(ps.u[i][1], 2);
    err2_sharp += std::pow(ps.u[i][0] - two_layer_sharp(y, kH, kHb, kN, kKp, kNu, kG), 2) +
                  std::pow(ps.u[i][1], 2);
    ref2 += u_ref * u_ref;
  }
  fmt::print(
      "two-layer channel: t = {:.3f} s, relative L2 error vs the ramp model {:.4f} (vs the "
      "sharp interface {:.4f}); interface band rho*/(n rho0) in [{:.4f}, {:.4f}] over {} "
      "samples\n",
      sim.time(), std::sqrt(err2 / ref2), std::sqrt(err2_sharp / ref2), band.min, band.max,
      band.samples);
  EXPECT_LT(std::sqrt(err2 / ref2), 0.05);
  ASSERT_GT(band.samples, 100u);
  EXPECT_GT(band.min, 0.9) << "voids in the interface band";
  EXPECT_LT(band.max, 1.1) << "clustering in the interface band";
}

// ---------------------------------------------------------------------------------------------
// Closed channel, clear water (docs/porous.md §8): walls top and bottom, periodic in x, no free
// surface, gravity with a slope S; the production scheme, no scheme keys (the benchmark's
// `channel_closed`, in which the legacy default scheme lost a particle at 157 m/s in step 4
// before its fix). Inviscid: the water accelerates uniformly, u = g S t, and stays hydrostatic,
// dp/dy = rho0 g_y (the level is free).

TEST(ClosedChannel, ProductionSchemeStaysHydrostaticAndAcceleratesUniformly) {
  const CaseSpec spec = test::case_from_yaml(R"(
name: closed_channel
domain: {min: [0, -0.05], max: [0.6, 0.2], periodic: [true, false]}
physics: {gravity: [0, -9.81], slope: 0.01, density: 1000, viscosity: 1.0e-6}
numerics: {dx: 0.01}
fluid:
  - box: {min: [0, 0], max: [0.6, 0.15]}
walls:
  - tank: {min: [0, 0], max: [0.6, 0.15], sides: [bottom, top]}
time: {end: 1.0}
)");
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  Simulation sim(spec);
  const auto& ps = sim.particles();
  constexpr Real kRho0 = 1000.0;
  const VecD g = solver_params_from_case(spec).gravity;  // tilted by the slope
  const Real gx = g[0];
  Real rho_lo = 1e30, rho_hi = 0, vy_max = 0;
  for (int s = 0; s < 30; ++s) {
    const StepStats st = sim.step(1.0);
    ASSERT_EQ(st.surface_particles, 0u) << "no free surface in a closed channel";
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (ps.kind[i] != ParticleKind::fluid) continue;
      rho_lo = std::min(rho_lo, ps.rho[i] / kRho0), rho_hi = std::max(rho_hi, ps.rho[i] / kRho0);
      vy_max = std::max(vy_max, std::abs(ps.u[i][1]));
    }
  }
  // The level is free (the singular solve's gauge); the hydrostatic slope is not.
  Real ux = 0, sy = 0, sp = 0, syy = 0, syp = 0;
  std::size_t nf = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    const Real y = ps.r[i][1];
    ux += ps.u[i][0], ++nf;
    sy += y, sp += ps.p[i], syy += y * y, syp += y * ps.p[i];
  }
  const auto cnt = static_cast<Real>(nf);
  ux /= cnt;
  const Real dpdy = (cnt * syp - sy * sp) / (cnt * syy - sy * sy);
  fmt::print(
      "closed channel: t = {:.3f} s, mean u = {:.4e} m/s (g S t = {:.4e}), max |v| = "
      "{:.2e} m/s, rho*/rho0 in [{:.4f}, {:.4f}], dp/dy / (rho0 g_y) = {:.4f}\n",
      sim.time(), ux, gx * sim.time(), vy_max, rho_lo, rho_hi, dpdy / (kRho0 * g[1]));
  EXPECT_NEAR(ux, gx * sim.time(), 0.01 * gx * sim.time());
  EXPECT_LT(vy_max, 0.01 * gx * sim.time());
  EXPECT_GT(rho_lo, 0.99);
  EXPECT_LT(rho_hi, 1.01);
  EXPECT_NEAR(dpdy / (kRho0 * g[1]), 1.0, 0.02);
}

// ---------------------------------------------------------------------------------------------
// Hydrostatic tank with a porous layer on its bed

constexpr Real kTankH = 0.1, kLayer = 0.03, kGrav = 9.81, kRho = 1000.0;

std::string porous_tank_case(const std::string& numerics, const std::string& nu) {
  // The zone reaches into the bed wall so that the bed is no porous/clear interface.
  return test::water_tank_yaml("porous_hydrostatic", numerics, nu,
                               "porous:\n"
                               "  - box: {min: [-0.02, -0.02], max: [0.22, 0.03]}\n"
                               "    porosity: 0.49\n"
                               "    d50: 0.0159\n");
}

struct PorousTankResult {
  Real max_speed = 0;      ///< over the second half of the run [m/s]
  Real p_error_layer = 0;  ///< mean |p - rho0 g (H - y)| over particles with n = n_w [Pa]
  Real p_mean_ratio = 0;   ///< mean p / (rho0 g (H - y)) over the same particles
  Real dpdy = 0;           ///< least-squares slope of p(y) over the same particles [Pa/m]
  std::size_t in_layer = 0;
  BandDensity band;  ///< the interface band |y - layer top| < dx, every step
};

PorousTankResult run_porous_tank(const CaseSpec& spec, Real t_end) {
  Simulation sim(spec);
  PorousTankResult res;
  const auto& ps = sim.particles();
  const Real dx = spec.numerics.dx;
  test::run_until(sim, t_end, [&](const Simulation& s, const StepStats&) {
    if (s.time() > 0.5 * t_end) res.max_speed = std::max(res.max_speed, s.totals().max_speed);
    res.band.sample(ps, kLayer, dx, kRho);
  });
  Real sy = 0, sp = 0, syy = 0, syp = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid || ps.n[i] > 0.49 + 1e-9) continue;
    const Real y = ps.r[i][1];
    sy += y, sp += ps.p[i], syy += y * y, syp += y * ps.p[i];
    const Real p_ref = kRho * kGrav * (kTankH - ps.r[i][1]);
    res.p_error_layer += std::abs(ps.p[i] - p_ref);
    res.p_mean_ratio += ps.p[i] / p_ref;
    ++res.in_layer;
  }
  if (res.in_layer > 0) {
    const auto cnt = static_cast<Real>(res.in_layer);
    res.dpdy = (cnt * syp - sy * sp) / (cnt * syy - sy * sy);
    res.p_error_layer /= static_cast<Real>(res.in_layer);
    res.p_mean_ratio /= static_cast<Real>(res.in_layer);
  }
  fmt::print(
      "porous tank: max speed {:.3e} m/s ({:.2e} sqrt(gH)), layer p / (rho0 g (H - y)) = "
      "{:.4f}, mean |p - rho0 g (H - y)| = {:.2f} Pa over {} particles, dp/dy / (-rho0 g) = "
      "{:.4f}\n",
      res.max_speed, res.max_speed / std::sqrt(kGrav * kTankH), res.p_mean_ratio, res.p_error_layer,
      res.in_layer, -res.dpdy / (kRho * kGrav));
  fmt::print("porous tank: interface band rho*/(n rho0) in [{:.4f}, {:.4f}] over {} samples\n",
             res.band.min, res.band.max, res.band.samples);
  return res;
}

// The production scheme, no scheme keys, inviscid water (as the clear-water tank of
// test_hydrostatic.cpp: gravity enters its PPE as the Laplacian of its potential, so that the
// hydrostatic field is an exact discrete solution inside the layer too).
TEST(PorousHydrostatic, LayerOnBedStaysAtRestWithWaterPressure) {
  const CaseSpec spec =
      test::case_from_yaml(porous_tank_case("{dx: 0.005, dt_max: 2.0e-3}", "1.0e-6"));
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  const PorousTankResult r = run_porous_tank(spec, 0.5);
  ASSERT_GT(r.in_layer, 30u);
  EXPECT_LT(r.max_speed, 0.01 * std::sqrt(kGrav * kTankH));
  // The slope decides between rho0 g and n rho0 g; the level is the water's depth H (the
  // surface particles hold the pressure of their half spacing of water).
  EXPECT_NEAR(-r.dpdy / (kRho * kGrav), 1.0, 0.03) << "n rho0 g would give 0.49";
  EXPECT_NEAR(r.p_mean_ratio, 1.0, 0.03) << "n rho0 g (H - y) would give 0.49";
  EXPECT_LT(r.p_error_layer, 0.03 * kRho * kGrav * kTankH);
  // The interface band keeps the number density n / dx^2 within 10 %: no clustering, no voids.
  ASSERT_GT(r.band.samples, 1000u);
  EXPECT_GT(r.band.min, 0.9) << "voids in the interface band";
  EXPECT_LT(r.band.max, 1.1) << "clustering in the interface band";
}

// ---------------------------------------------------------------------------------------------
// Still water around a porous block with vertical faces (docs/flumes.md at 836830c,
// "Still water around a porous block"): the paper's
// block (0.15 m x 0.075 m, n = 0.349, d50 = 0.01 m) on the bed of a periodic tank, 0.22 m of
// water, dx = 0.01 m, now the production scheme (no scheme keys; at 836830c the legacy
// consistent projection with the corrected gradient). The block's lattice (dx / sqrt(n) = 1.69 dx)
// and the clear one left 2.6 dx between row centres at its top face; that clear row summed to rho*
// = 0.77 n rho0 and 11 of its particles took p = 0 inside the water: 0.14 m/s after one step. The
// interface packing now moves the clear side within a kernel support of the layer
// (physics/packing.hpp) and the porous free-surface test asks the volume sum as well
// (boundary/free_surface.hpp). Half the documented tank's width (0.5 m), so that it runs in
// seconds, the block's faces on the same lattice lines as there (x = 0.2, 0.35: cell faces of the
// dx lattice). The same block shifted by half a cell: the next test.

/// The still tank of docs/flumes.md at 836830c at half its width: 0.22 m of water on a bed of 3
/// wall layers, the paper's block (n = 0.349, d50 = 0.01 m) from x0 to x1 on the bed, dx = 0.01 m;
/// `numerics` adds to the numerics map (YAML flow text).
std::string still_block_case(Real x0, Real x1, const std::string& numerics) {
  return fmt::format(R"(
name: still_block
domain: {{min: [0, -0.03], max: [0.5, 0.4], periodic: [true, false]}}
physics: {{gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}}
numerics: {{dx: 0.01, cfl: 0.2, dt_max: 0.005, {}}}
fluid:
  - box: {{min: [0, 0], max: [0.5, 0.22]}}
walls:
  - tank: {{min: [0, 0], max: [0.5, 0.4], sides: [bottom]}}
porous:
  - box: {{min: [{}, -0.03], max: [{}, 0.075]}}
    porosity: 0.349
    d50: 0.01
time: {{end: 1}}
)",
                     numerics, x0, x1);
}

TEST(PorousStillWater, BlockOnBedStaysAtRestWithNoInteriorSurface) {
  constexpr Real H = 0.22, dx = 0.01;
  const CaseSpec spec =
      test::case_from_yaml(still_block_case(0.2, 0.35, "ppe: {tolerance: 1.0e-8}"));
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  Simulation sim(spec);
  const auto& ps = sim.particles();
  Real max_speed = 0;
  std::size_t interior_flags = 0, steps = 0;
  Real worst_y = 0;
  test::run_until(sim, 0.2, [&](const Simulation& s, const StepStats&) {
    ++steps;
    max_speed = std::max(max_speed, s.totals().max_speed);
    // The surface band: the top rows, y > H - 3 dx. Anything flagged below it is inside the water.
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (ps.kind[i] != ParticleKind::fluid || !ps.surface[i] || ps.r[i][1] > H - 3 * dx) continue;
      ++interior_flags;
      worst_y = ps.r[i][1];
    }
  });
  fmt::print(
      "still block: {} steps to t = {:.3f} s, max speed {:.3e} m/s ({:.2e} sqrt(gH)), {} "
      "interior surface flags (last at y = {:.4f})\n",
      steps, sim.time(), max_speed, max_speed / std::sqrt(kGrav * H), interior_flags, worst_y);
  EXPECT_GE(sim.time(), 0.2 - 1e-12);
  EXPECT_LT(max_speed, 0.01 * std::sqrt(kGrav * H));
  EXPECT_EQ(interior_flags, 0u);
}

// A low-porosity block, the 60 m flume's n = 0.25 (docs/flumes.md at 836830c): its lattice spacing
// dx / sqrt(n) = 2 dx leaves h / spacing = 0.65 at h = 1.3 dx, a particle sees only its four
// nearest neighbours (2h = 2.6 dx), the consistent operator's stencil splits into decoupled
// sub-lattices and the pressure in the block takes an odd-even pattern (rows alternating by
// -1.1 / +1.2 / -2.5 / +0.6 / -4.0 kPa about the hydrostatic field after one step; 0.12 m/s after
// four, falling). numerics.h_scaling: porosity gives the block's particles h = 1.3 dx / sqrt(n),
// the same h / spacing as in clear water (docs/porous.md §11); the production scheme (no scheme
// keys) then keeps the water at rest with p = rho0 g (H - y) in the block, H = 2.4 m the depth
// of the water's volume (its surface particles hold the pressure of their half spacing,
// docs/decisions/0010; the legacy scheme, p = 0 on the top row, was held to the level of that
// row). A 5 m periodic tank, 2.4 m of water on a bed of 5 wall layers (the
// support of the block's h, 2 h - dx / 2 = 4.7 dx, case_loader's check),
// dx = 0.1 m, the 1.2 m x 1.2 m block (d50 = 0.15 m) on the bed at x = 2 m.
TEST(PorousStillWater, LowPorosityBlockStaysAtRestWithScaledSmoothingLength) {
  constexpr Real H = 2.4;
  const CaseSpec spec = test::case_from_yaml(R"(
name: low_porosity_block
domain: {min: [0, -0.5], max: [5.0, 3.6], periodic: [true, false]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics:
  dx: 0.1
  h_scaling: porosity
  wall_layers: 5
  cfl: 0.2
  dt_max: 0.01
  ppe: {tolerance: 1.0e-8}
fluid:
  - box: {min: [0, 0], max: [5.0, 2.4]}
walls:
  - tank: {min: [0, 0], max: [5.0, 3.6], sides: [bottom]}
porous:
  - box: {min: [2.0, -0.5], max: [3.2, 1.2]}
    porosity: 0.25
    d50: 0.15
time: {end: 1}
)");
  ASSERT_EQ(spec.numerics.h_scaling, HScalingKind::porosity);
  Simulation sim(spec);
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  const auto& ps = sim.particles();
  Real max_speed = 0;
  test::run_until(sim, 0.2, [&](const Simulation& s, const StepStats&) {
    max_speed = std::max(max_speed, s.totals().max_speed);
  });
  Real worst_p = 0;
  std::size_t in_block = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid || ps.n[i] >= 0.5) continue;
    ++in_block;
    worst_p = std::max(worst_p, std::abs(ps.p[i] - kRho * kGrav * (H - ps.r[i][1])));
  }
  fmt::print(
      "low-porosity block (n = 0.25), h scaled: max speed {:.3e} m/s over 0.2 s, largest "
      "|p - rho0 g (H - y)| in the block {:.3e} Pa ({} particles at n < 0.5)\n",
      max_speed, worst_p, in_block);
  EXPECT_GE(sim.time(), 0.2 - 1e-12);
  ASSERT_GT(in_block, 20u);
  EXPECT_LT(max_speed, 1e-6 * std::sqrt(kGrav * H));
  EXPECT_LT(worst_p, 1e-4 * kRho * kGrav * H);
}

// A current through a low-porosity block: a 12 m periodic channel, 0.6 m of water at
// U0 = 0.5 m/s held by the damping zone, a 0.3 m x 0.3 m block on the bed at n = 0.25 (the
// 60 m flume's n = 0.25 block at a quarter of its size, dx = 0.05 m), h scaled with the
// porosity and the flume scheme (cases/flume60_b12_n025.yaml). Particles laid at the number
// density n / dx^2 sum, just inside the block's faces, to up to 1.4 n rho0: the kernel (2.6 dx)
// is wider than the interface layer (2 dx). Compared with n(x) rho0 that reads as compression:
// the sane band (1.5 n rho0) stops the run at step 2, t = 0.02 s, on the upstream face. Compared
// with the kernel average of n (numerics.porosity_reference: kernel, docs/porous.md §12) the
// water in and around the block keeps rho* within a few per cent of its reference while the
// current passes through it, and the channel keeps its volume.
// The production scheme (no scheme keys). Its compression relaxation beside a zone acts, with h
// scaling, against the kernel reference only (decision 0010 item 7): the point reference stops
// at t = 0.06 s as it should; with the kernel reference rho* / (n_ref rho0) around the block
// stays within [0.868, 1.119] (at the plain zone band of 15 %: up to 1.216).
std::string low_porosity_channel(const std::string& reference) {
  return fmt::format(R"(
name: low_porosity_channel
domain: {{min: [0, -0.25], max: [12.0, 1.0], periodic: [true, false]}}
physics: {{gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}}
numerics:
  dx: 0.05
  h_scaling: porosity
  wall_layers: 5
  porosity_reference: {}
  cfl: 0.2
  dt_max: 0.02
  shifting: {{enabled: true, coefficient: 2.0}}
fluid:
  - box: {{min: [0, 0], max: [12.0, 0.6]}}
    initial_velocity: {{type: uniform, value: [0.5, 0]}}
walls:
  - tank: {{min: [0, 0], max: [12.0, 1.0], sides: [bottom]}}
porous:
  - box: {{min: [6.0, -0.25], max: [6.3, 0.3]}}
    porosity: 0.25
    d50: 0.0375
flow:
  damping_zone: {{x_min: 10.0, x_max: 12.0, velocity: 0.5, tau: 0.2, drive_time: 2.0,
                 drive_proportional: channel}}
time: {{end: 2}}
)",
                     reference);
}

TEST(PorousCurrent, LowPorosityBlockKeepsItsDensityWithTheKernelReference) {
  constexpr Real kEnd = 2.0, kDx = 0.05;
  {
    Simulation point(test::case_from_yaml(low_porosity_channel("point")));
    EXPECT_THROW(test::run_until(point, 0.2), InstabilityError);
    fmt::print("point reference: stopped at t = {:.3f} s\n", point.time());
    EXPECT_LT(point.time(), 0.1);
  }
  Simulation sim(test::case_from_yaml(low_porosity_channel("kernel")));
  const auto& ps = sim.particles();
  const Real ideal = static_cast<Real>(ps.count(ParticleKind::fluid)) * kDx * kDx;  // sum m / rho0
  Real worst_volume = 0, lo = 1, hi = 1, block_speed = 0;
  std::size_t steps = 0, in_block = 0;
  test::run_until(sim, kEnd, [&](const Simulation& s, const StepStats&) {
    ++steps;
    worst_volume = std::max(worst_volume, std::abs(s.totals().volume / ideal - 1));
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const VecD& r = ps.r[i];
      if (ps.kind[i] != ParticleKind::fluid || ps.surface[i] || r[0] < 5.8 || r[0] > 6.5 ||
          r[1] > 0.45)
        continue;
      const Real e = ps.rho[i] / (ps.n_ref[i] * kRho);
      lo = std::min(lo, e);
      hi = std::max(hi, e);
    }
  });
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid || ps.n[i] > 0.5) continue;
    ++in_block;
    block_speed = std::max(block_speed, norm(ps.u[i]));
  }
  fmt::print(
      "kernel reference: {} steps to t = {:.3f} s, rho*/(n_ref rho0) around the block in "
      "[{:.3f}, {:.3f}], volume within {:.3f} % of sum m/rho0, {} particles in the block, "
      "fastest {:.3f} m/s\n",
      steps, sim.time(), lo, hi, 100 * worst_volume, in_block, block_speed);
  EXPECT_GE(sim.time(), kEnd - 1e-12);
  // The extremes over ~100 particles and every step (measured 0.868 and 1.119): the projection
  // holds the divergence and relaxes compression beyond 5 % of n_ref rho0, so a few per cent
  // per particle remain; with the point reference the same particles reach 1.5.
  EXPECT_GT(lo, 0.85);
  EXPECT_LT(hi, 1.15);
  // Against sum m / rho0 (measured 0.23 %, most of it the first step's).
  EXPECT_LT(worst_volume, 0.01);
  // The block still holds its water: 0.3 m x 0.3 m at the number density n / dx^2 is 9
  // particles (measured 10-12 at t = 2 s).
  ASSERT_GE(in_block, 9u);
  // The pore water moves (the block is no wall) and slower than the current over it.
  EXPECT_GT(block_speed, 0.05);
  EXPECT_LT(block_speed, 1.0);
}

// The shifted block of the test above under the production scheme (no scheme keys): its
// renormalised gradient is exact for the hydrostatic field beside faces on lattice points too.
// The bounds of the split's test: max speed under 1e-6 sqrt(g H) over 0.2 s and the pressure
// in the block rho0 g (H - y) within 1e-6 rho0 g H, H = 0.22 m the water's depth (the split's
// p = 0 on the top row gave its level), and no interior surface flag.
TEST(PorousStillWater, ShiftedBlockStaysAtRestWithTheProductionScheme) {
  constexpr Real H = 0.22, dx = 0.01;
  const CaseSpec spec =
      test::case_from_yaml(still_block_case(0.175, 0.325, "ppe: {tolerance: 1.0e-8}"));
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  Simulation sim(spec);
  const auto& ps = sim.particles();
  Real max_speed = 0;
  std::size_t interior_flags = 0;
  test::run_until(sim, 0.2, [&](const Simulation& s, const StepStats&) {
    max_speed = std::max(max_speed, s.totals().max_speed);
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.kind[i] == ParticleKind::fluid && ps.surface[i] && ps.r[i][1] < H - 3 * dx)
        ++interior_flags;
  });
  Real worst_p = 0;
  std::size_t in_block = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid || ps.zone[i] != 0 || ps.n[i] >= 0.5) continue;
    ++in_block;
    worst_p = std::max(worst_p, std::abs(ps.p[i] - kRho * kGrav * (H - ps.r[i][1])));
  }
  fmt::print(
      "shifted still block, production scheme: max speed {:.3e} m/s ({:.2e} sqrt(gH)) "
      "over 0.2 s, {} interior surface flags, largest |p - rho0 g (H - y)| in the block "
      "{:.3e} Pa ({} particles)\n",
      max_speed, max_speed / std::sqrt(kGrav * H), interior_flags, worst_p, in_block);
  ASSERT_GT(in_block, 25u);
  EXPECT_LT(max_speed, 1e-6 * std::sqrt(kGrav * H));
  EXPECT_EQ(interior_flags, 0u);
  EXPECT_LT(worst_p, 1e-6 * kRho * kGrav * H);
}

// Not tested here: the legacy default scheme (symmetric gradient) in a viscous liquid (nu = 1e-2,
// stiff drag dt a ~ 60, the case that needs the pressure implicit with the drag, docs/porous.md
// §5): it ran for more than three minutes at dx = 0.005 m (the viscous step limit), over the budget
// of `make test`; the symmetric gradient is also unstable in the porous channel (docs/porous.md
// §8).

}  // namespace
}  // namespace porosph
