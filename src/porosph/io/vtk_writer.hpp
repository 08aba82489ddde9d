#pragma once
// VTK output: one particle snapshot as VTK XML PolyData (.vtp) and the ParaView time series
// (.pvd) that lists the snapshots.
//
// The .vtp is binary with raw appended data (header_type UInt64, little endian), the fastest
// form both VTK and ParaView read. Each particle is one point and one Verts cell, so ParaView
// shows the points without a filter. Files are written through write_file_atomic.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "porosph/core/types.hpp"
#include "porosph/particles/particle_store.hpp"

namespace porosph {

/// Writes the particles of kind `which` to `file` (.vtp), z = 0.
///
/// Point arrays: id (Int64), velocity u [m/s] (Float64 x3), pressure p [Pa], density rho
/// [kg/m^3], porosity n [-], zone (Int32), surface (UInt8), superficial_velocity q = n u [m/s]
/// (Float64 x3), div_u [1/s], kind (UInt8). Field data: TIME [s] (Float64, 1 tuple).
/// Throws IoError if the file cannot be written.
void write_vtp(const std::filesystem::path& file, const ParticleStore& ps, ParticleKind which,
               Real time);

/// A ParaView collection (.pvd) listing snapshots by time. Every add() rewrites the whole file
/// atomically, so the .pvd on disk is always complete and lists only files already written.
class PvdSeries {
 public:
  using Entry = std::pair<Real, std::string>;  ///< (time [s], .vtp path relative to the .pvd)

  explicit PvdSeries(std::filesystem::path pvd_file);

  /// Appends a snapshot and rewrites the .pvd. Throws IoError on write failure.
  void add(Real time, const std::string& vtp_relative_path);

  /// Drops the entries with time > `time` (a restart from an earlier checkpoint) and rewrites
  /// the .pvd. Does nothing (and writes nothing) if no entry is later than `time`.
  void truncate_after(Real time);

  /// Reads back a .pvd written by this class (one DataSet element per line). Throws IoError if
  /// it cannot be read or a DataSet line is malformed.
  [[nodiscard]] static PvdSeries resume(const std::filesystem::path& pvd_file);

  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  void write() const;

  std::filesystem::path file_;
  std::vector<Entry> entries_;
};

}  // namespace porosph
