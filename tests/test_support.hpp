#pragma once
// Helpers shared by the tests: building cases in code and reading shared/ validation data.

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "porosph/io/case_loader.hpp"

namespace porosph::test {

inline std::string shared_path(const std::string& rel) {
  return std::string(POROSPH_SHARED_DIR) + "/" + rel;
}

/// Reads a CSV of numbers with one header line.
inline std::vector<std::vector<double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

inline CaseSpec case_from_yaml(const std::string& text) {
  return load_case_from_string(text, "test-case.yaml");
}

}  // namespace porosph::test
