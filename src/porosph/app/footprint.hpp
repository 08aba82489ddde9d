#pragma once
// What a case will need, known before any particle is placed (docs/reliability.md, "Limits"):
// the particle counts from the geometry's areas and lattice counts, the memory of a run from the
// measured bytes per particle, and the refusal of a case that would not fit.
//
// A typo in numerics.dx (1e-5 for 1e-2) asks for a billion particles; filling them would take
// the machine's memory before any check could run. The estimate costs O(regions x zones x
// vertices) whatever dx is.

#include <filesystem>
#include <optional>
#include <string>

#include "porosph/io/case_spec.hpp"

namespace porosph {

/// Particles the case will build at t = 0 (doubles: an absurd dx gives a huge number, not an
/// overflow).
struct ParticleEstimate {
  Real fluid = 0;  ///< clear-water dx lattice of each fluid region plus each porous lattice
  Real wall = 0;   ///< tank layers and solid wall regions
  [[nodiscard]] Real total() const { return fluid + wall; }
};

/// The estimate of a case: particles, and what else grows with dx or the domain.
struct Footprint {
  ParticleEstimate particles;
  Real cells = 0;        ///< cells of the finest cell grid over the domain (dx / 2, the overlap check)
  Real table_nodes = 0;  ///< nodes of the kernel-porosity tables (numerics.porosity_reference: kernel)
  Real grid_nodes = 0;   ///< nodes of output.grid
  /// Lattice points the filling tests for containment: the bounding-box lattice of each polygon
  /// region, and each porous lattice over its overlap box. A thin slanted polygon holds few
  /// particles and a vast bounding box.
  Real lattice_tests = 0;
  /// Peak resident memory of the particles and what grows with them [B]: kBaseBytes, the larger
  /// of the particles' and the fine cell grid's share (they do not live at once), the tables
  /// and the output grid.
  Real bytes = 0;
  /// At least this many steps: time.end over the longest step, numerics.dt_max, which the run
  /// also cuts to land on every output and probe time.
  Real steps = 0;
  Real snapshots = 0;      ///< output times, t = 0 included
  Real probe_samples = 0;  ///< probe sample times, t = 0 included (0 without probes)
  /// The records a run holds in memory as text until its end [B]: timeseries.csv (a row per
  /// step) and the probe files (a row per sample), and the sections read back for their means.
  Real series_bytes = 0;
  Real disk_bytes = 0;     ///< written to the output folder by the whole run [B]
};

/// Peak resident memory of a run per particle [B], and of a run with (almost) none [B]: above
/// the measured slopes (3,640 B with cg_jacobi, 3,760 B with amg_pcg) and the 23 MiB that MPI
/// and hypre take at start (bench/memory_per_particle.sh, docs/reliability.md "Limits").
inline constexpr Real kBytesPerParticle = 4000.0;
inline constexpr Real kBaseBytes = 32.0 * 1024 * 1024;
/// Per cell of the cell grids (neighbors/cell_list.cpp: start, adjacency, the counting sort's
/// copy: 15 int32), per table node (the table and the quadrature's grid: 2 doubles) and per
/// output grid node (grid_output.hpp: 11 doubles, and the text of one .vti) [B]; counted.
inline constexpr Real kBytesPerCell = 60.0;
inline constexpr Real kBytesPerTableNode = 16.0;
inline constexpr Real kBytesPerGridNode = 120.0;
/// On disk, per fluid particle of a .vtp snapshot (measured: 100 B at 57,000 particles, 135 B at
/// 2,500), per particle of a checkpoint (166 B), per grid node of a .vti (64 B), and per
/// number of a CSV row held as text (at most 16 digits and a comma) [B].
inline constexpr Real kBytesPerSnapshotParticle = 140.0;
inline constexpr Real kBytesPerCheckpointParticle = 170.0;
inline constexpr Real kBytesPerGridNodeSnapshot = 70.0;
inline constexpr Real kBytesPerCsvValue = 17.0;

/// Particles and cells a run may have whatever the memory: the neighbour list and the cell
/// grid index them with 32-bit integers.
inline constexpr Real kMaxIndexable = 2147483647.0;

/// Lattice points the filling may test (Footprint::lattice_tests): some minutes of work.
inline constexpr Real kMaxLatticeTests = 1e10;

/// The estimate, from the case alone (no allocation that grows with dx).
[[nodiscard]] Footprint estimate_footprint(const CaseSpec& spec);

/// Memory this process may still take [B], and where that figure comes from: the least of
/// MemAvailable in /proc/meminfo, the room left under the cgroup's memory.max (cgroup v2) and
/// the address-space limit (ulimit -v). nullopt where none is known.
struct MemoryRoom {
  Real bytes = 0;
  std::string source;
};
[[nodiscard]] std::optional<MemoryRoom> available_memory();

/// Limits given on the command line; absent: the memory available, the free space of the
/// output folder's file system, and no particle limit.
struct ResourceLimits {
  std::optional<Real> max_bytes;      ///< --max-memory [B]
  std::optional<Real> max_particles;  ///< --max-particles
  std::optional<Real> max_disk;       ///< --max-disk [B]
};

/// The memory limit a case is checked against: --max-memory, else available_memory().
[[nodiscard]] std::optional<MemoryRoom> memory_limit(const ResourceLimits& limits);

/// Throws InputError, naming the case file, numerics.dx and its line, the estimate and the
/// limit, if the estimate exceeds a limit (memory, --max-particles, the 32-bit indices).
void check_footprint(const CaseSpec& spec, const Footprint& f, const ResourceLimits& limits);

/// Free space for `dir` [B]: that of the file system of its nearest existing ancestor.
[[nodiscard]] std::optional<Real> free_disk_space(const std::filesystem::path& dir);

/// Throws InputError, naming output.interval and time.end, the estimate and the limit, if the
/// run would write more than --max-disk, else more than the free space for `out_dir` (check
/// and run alike: check with the case's output.directory).
void check_disk(const CaseSpec& spec, const Footprint& f, const ResourceLimits& limits,
                const std::filesystem::path& out_dir);

/// "4G", "512M", "1.5GiB", "2000000000" -> bytes (K, M, G, T are powers of 1024). Throws
/// InputError naming `option` for anything else or a size that is not positive.
[[nodiscard]] Real parse_byte_size(const std::string& text, const std::string& option);

/// "123,456" below a billion, "1.23e+12" above; "12.3 MiB" / "4.5 GiB" for bytes.
[[nodiscard]] std::string count_text(Real n);
[[nodiscard]] std::string bytes_text(Real bytes);

}  // namespace porosph
