#pragma once
// Crash-safe file output.
//
// Every output file of a run (VTK, PVD, CSV, resolved case, summary) is written through
// write_file_atomic, so a reader never sees a half-written file: the bytes go to a temporary
// file beside the target, are fsync'ed, and the temporary is renamed over the target (rename is
// atomic within one file system on POSIX). On any failure the temporary is removed, the target
// keeps its previous content, and IoError says which file and why.

#include <filesystem>
#include <string_view>

namespace porosph {

/// Writes `bytes` to `file` atomically: temporary "<file>.tmp.<pid>" in the same directory,
/// write (every return value checked), fsync, close, rename over `file`, then a best-effort
/// fsync of the directory. Throws IoError naming `file` and the system error on failure; the
/// temporary is removed and an existing `file` is left untouched.
void write_file_atomic(const std::filesystem::path& file, std::string_view bytes);

/// Creates `dir` and any missing parents. Succeeds if it already is a directory; throws IoError
/// naming `dir` if it (or a parent) exists as something else or cannot be created.
void ensure_directory(const std::filesystem::path& dir);

}  // namespace porosph
