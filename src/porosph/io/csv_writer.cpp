#include "porosph/io/csv_writer.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>  // fmt::join (moved here in fmt 11)

#include <cstdio>
#include <fstream>
#include <exception>
#include <utility>

#include "porosph/core/error.hpp"
#include "porosph/io/atomic_file.hpp"

namespace porosph {

namespace {

/// Throws IoError if the header cannot form a valid single CSV line.
void check_columns(const std::filesystem::path& file, const std::vector<std::string>& columns) {
  if (columns.empty()) throw IoError(fmt::format("CSV '{}': no columns", file.string()));
  for (const std::string& c : columns) {
    if (c.find_first_of(",\"\n\r") != std::string::npos)
      throw IoError(fmt::format("CSV '{}': column name '{}' contains a comma, quote or newline",
                                file.string(), c));
  }
}

}  // namespace

CsvWriter::CsvWriter(std::filesystem::path file, std::vector<std::string> columns,
                     std::size_t flush_every)
    : file_(std::move(file)), columns_(std::move(columns)), flush_every_(flush_every) {
  check_columns(file_, columns_);
  if (flush_every_ == 0)
    throw IoError(fmt::format("CSV '{}': flush_every must be >= 1", file_.string()));
  content_ = fmt::format("{}\n", fmt::join(columns_, ","));
  write_file_atomic(file_, content_);
}

CsvWriter::CsvWriter(std::filesystem::path file, std::vector<std::string> columns,
                     std::size_t flush_every, Continue from)
    : file_(std::move(file)), columns_(std::move(columns)), flush_every_(flush_every) {
  check_columns(file_, columns_);
  if (flush_every_ == 0)
    throw IoError(fmt::format("CSV '{}': flush_every must be >= 1", file_.string()));
  std::ifstream in(file_);
  if (!in) throw IoError(fmt::format("cannot read '{}': no such file or not readable", file_.string()));
  const std::string header = fmt::format("{}", fmt::join(columns_, ","));
  std::string line;
  if (!std::getline(in, line) || line != header)
    throw IoError(fmt::format("CSV '{}': header '{}' differs from the expected '{}'",
                              file_.string(), line, header));
  content_ = header + "\n";
  while (rows_ < from.keep_rows && std::getline(in, line)) {
    content_ += line;
    content_ += '\n';
    ++rows_;
  }
  if (in.bad()) throw IoError(fmt::format("cannot read '{}'", file_.string()));
  if (rows_ < from.keep_rows)
    throw IoError(fmt::format("CSV '{}' holds {} rows, fewer than the {} to continue from",
                              file_.string(), rows_, from.keep_rows));
  write_file_atomic(file_, content_);
}

CsvWriter::~CsvWriter() {
  try {
    flush();
  } catch (const std::exception& e) {
    fmt::print(stderr, "porosph: error: {} ({} rows lost)\n", e.what(), pending_);
  }
}

void CsvWriter::row(const std::vector<Real>& values) {
  if (values.size() != columns_.size())
    throw IoError(fmt::format("CSV '{}': row has {} values but the table has {} columns",
                              file_.string(), values.size(), columns_.size()));
  content_ += fmt::format("{:.10g}\n", fmt::join(values, ","));
  ++rows_;
  if (++pending_ >= flush_every_) flush();
}

void CsvWriter::flush() {
  if (pending_ == 0) return;
  write_file_atomic(file_, content_);
  pending_ = 0;
}

}  // namespace porosph
