#pragma once
// CsvWriter: a time-series table (one row per call) that is complete on disk at all times.
//
// Choice: the table is kept in memory and the whole file is rewritten with write_file_atomic
// every `flush_every` rows and at close()/destruction. A reader (or a crash) therefore only
// ever sees a file of whole rows, never a torn last line, and a full disk leaves the previous
// complete file in place. The cost is O(file size) per flush, which is negligible for rows
// written at output intervals; a caller writing a row every step of a long run should raise
// `flush_every` (the rows since the last flush are then lost on a crash, never the file).

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "porosph/core/types.hpp"

namespace porosph {

class CsvWriter {
 public:
  /// Writes the header line `columns` (comma-separated) to `file` at once, so a bad path fails
  /// here. Throws IoError if the file cannot be written, `columns` is empty, a name contains
  /// a comma, quote or newline, or flush_every is 0.
  CsvWriter(std::filesystem::path file, std::vector<std::string> columns,
            std::size_t flush_every = 1);

  /// Continues the table of an earlier run (a restart): reads `file`, checks that its header
  /// is `columns`, keeps its first `keep_rows` data rows, drops the rest and rewrites the file
  /// at once. Throws IoError if the file cannot be read or written, its header differs, or it
  /// holds fewer than `keep_rows` rows (rows would be missing: a gap in the series).
  struct Continue {
    std::size_t keep_rows;
  };
  CsvWriter(std::filesystem::path file, std::vector<std::string> columns, std::size_t flush_every,
            Continue from);

  /// Flushes unwritten rows; a failure here is reported on stderr (destructors cannot throw).
  ~CsvWriter();

  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  CsvWriter(CsvWriter&&) = delete;
  CsvWriter& operator=(CsvWriter&&) = delete;

  /// Appends one row, values formatted "%.10g"; rewrites the file every flush_every rows.
  /// Throws IoError naming the file if values.size() != columns().size() (nothing is appended)
  /// or the write fails (the row stays in memory and is written by the next flush).
  void row(const std::vector<Real>& values);

  /// Writes the file now if rows are pending. Throws IoError on failure.
  void flush();

  /// flush(); further rows are still accepted (close is idempotent).
  void close() { flush(); }

  [[nodiscard]] std::size_t rows() const { return rows_; }
  [[nodiscard]] const std::vector<std::string>& columns() const { return columns_; }
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  std::vector<std::string> columns_;
  std::size_t flush_every_;
  std::string content_;      ///< header and every row, exactly the file's intended bytes
  std::size_t rows_ = 0;     ///< data rows appended so far
  std::size_t pending_ = 0;  ///< rows appended since the last successful write
};

}  // namespace porosph
