#pragma once
// Probes: SPH interpolation of U, V, p and porosity n at arbitrary points, and the CSV files of
// the case's probes (points, vertical sections, mean and RMS profiles).
//
// Interpolation at a point x from the fluid particles j within the kernel support, with
// V_j = m_j / rho_j and W_j = W(|x - r_j|):
//   shepard:          f(x) = sum_j V_j f_j W_j / sum_j V_j W_j   (zeroth-order consistent)
//   linear_corrected: f(x) = a_0 of the weighted least-squares plane a_0 + a . (r_j - x)
//                     through the f_j with weights V_j W_j, i.e. the 3x3 moment system
//                     sum_j V_j W_j P_j P_j^T a = sum_j V_j W_j P_j f_j, P_j = (1, r_j - x)
//                     (first-order MLS, Dilts 1999; Bonet & Lok 1999): linear fields exactly.
// The probes use linear_corrected; where the moment matrix is near singular (fluid on one side
// only, e.g. at the free surface) that point falls back to shepard. A point whose Shepard sum
// sum_j V_j W_j is below kDryFraction (a full support gives about 1) has no value (NaN).

#include <filesystem>
#include <memory>
#include <vector>

#include "porosph/io/case_spec.hpp"
#include "porosph/kernels/kernel.hpp"
#include "porosph/neighbors/periodicity.hpp"
#include "porosph/particles/particle_store.hpp"

namespace porosph {

enum class ProbeInterpolation { shepard, linear_corrected };

/// Interpolated fields at one point; NaN where the point is dry (see kDryFraction).
struct ProbeSample {
  Real u = 0;  ///< U [m/s]
  Real v = 0;  ///< V [m/s]
  Real p = 0;  ///< pressure [Pa]
  Real n = 0;  ///< porosity [-]
};

/// Below this Shepard sum sum_j V_j W_j a point has no value.
inline constexpr Real kDryFraction = 0.2;

/// The fluid particles binned once into cells of the kernel support, for queries at any point.
class ProbeSampler {
 public:
  /// rho0: the reference density, used for V_j where rho_j is not yet computed (t = 0).
  /// h_scaled: numerics.h_scaling porosity, particle j then reaches support s_j = n_j^-1/2
  /// times farther (a gather with its own smoothing length), max_scale the largest s_j.
  ProbeSampler(const ParticleStore& ps, const Kernel& kernel, const Periodicity& per, Real rho0,
               bool h_scaled = false, Real max_scale = 1.0);

  [[nodiscard]] ProbeSample at(const Vec2& x, ProbeInterpolation how) const;

 private:
  template <class Fn>
  void for_each_near(const Vec2& x, Fn&& fn) const;

  const ParticleStore& ps_;
  Kernel kernel_;
  Periodicity per_;
  Real rho0_;
  bool h_scaled_;
  Real cell_;
  std::array<int, 2> ncell_{};
  std::vector<std::size_t> start_;   ///< CSR offsets per cell
  std::vector<std::size_t> items_;   ///< fluid slots sorted by cell
};

/// The points of a section, bottom to top, both ends included.
[[nodiscard]] std::vector<Vec2> section_points(const ProbeSectionSpec& s);

/// Mean and RMS of the fluctuation at each point of a section.
struct SectionMean {
  std::vector<Real> y, u_mean, u_rms, v_mean, v_rms;
};

/// Averages the rows (t, y, U, V, ...) of a section series with start <= t <= end, per point in
/// the order of `ys`; NaN values are skipped; a point without a valid sample gets NaN.
[[nodiscard]] SectionMean section_mean(const std::vector<std::vector<Real>>& rows,
                                       const std::vector<Real>& ys, Real start, Real end);

/// Writes probes/ of an output folder: one sample() per sampling time, finish() at the end.
class ProbeRecorder {
 public:
  /// A fresh series (samples_kept = 0) or the continuation of one (a resume: the first
  /// samples_kept samples of the files are kept, the rest dropped).
  ProbeRecorder(const std::filesystem::path& out_dir, const ProbesSpec& spec,
                std::size_t samples_kept, bool resuming);
  ~ProbeRecorder();
  ProbeRecorder(const ProbeRecorder&) = delete;
  ProbeRecorder& operator=(const ProbeRecorder&) = delete;

  void sample(Real t, const ProbeSampler& sampler);
  void flush();
  /// Flushes, then writes probes/<section>_mean.csv from the section files.
  void finish(Real t_end);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace porosph
