// Smagorinsky SPS eddy viscosity (Shao & Gotoh 2005): for a linear shear flow u = (gamma y, 0)
// the strain-rate magnitude |S| = sqrt(2 S:S) is gamma exactly, so nu_t = (Cs dx)^2 gamma; for a
// pure strain u = (e x, -e y) it is 2 e. The renormalised gradient is exact for linear fields.

#include <gtest/gtest.h>

#include <cmath>

#include "porosph/physics/turbulence.hpp"

namespace porosph {
namespace {

template <class Field>
Real strain_at_centre(Field&& u_of) {
  const Real dx = 0.01, h = 1.3 * dx, rho0 = 1000.0;
  ParticleStore ps;
  const int n = 20;
  std::size_t centre = 0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const VecD x{{(i + 0.5) * dx, (j + 0.5) * dx}};
      ps.push_back(x, u_of(x), rho0 * dx * dx, ParticleKind::fluid, j * n + i);
      if (i == n / 2 && j == n / 2) centre = ps.size() - 1;
    }
  }
  Periodicity per{VecD{{-1, -1}}, VecD{{2, 2}}, {false, false}};
  CellGrid grid(per, 2 * h);
  NeighborList nl;
  nl.build(grid, per, ps.r, 2 * h);
  const PairContext ctx{nl, per, ps.r, 2 * h};
  return strain_rate_magnitude(CubicSpline(h), ctx, ps, centre, rho0);
}

TEST(Smagorinsky, LinearShearGivesTheShearRate) {
  const Real gamma = 3.0;
  const Real s = strain_at_centre([&](const VecD& x) { return VecD{{gamma * x[1], 0.0}}; });
  EXPECT_NEAR(s, gamma, 1e-9 * gamma);
  EXPECT_NEAR(smagorinsky_viscosity(0.12, 0.01, s), 0.12 * 0.12 * 1e-4 * gamma, 1e-15);
}

TEST(Smagorinsky, PureStrainGivesTwiceTheRate) {
  const Real e = 0.7;
  const Real s = strain_at_centre([&](const VecD& x) { return VecD{{e * x[0], -e * x[1]}}; });
  EXPECT_NEAR(s, 2.0 * e, 1e-9);
}

TEST(Smagorinsky, RigidRotationHasNoStrain) {
  const Real w = 2.0;
  const Real s = strain_at_centre([&](const VecD& x) { return VecD{{-w * x[1], w * x[0]}}; });
  EXPECT_NEAR(s, 0.0, 1e-9);
}

}  // namespace
}  // namespace porosph
