#pragma once
// Helpers shared by the tests: building cases in code, reading files and the shared/ validation
// data, scratch folders, and the message of an error a test expects. The helpers for tests that
// build particles or run a Simulation are in test_support_sim.hpp.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "porosph/core/error.hpp"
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

/// The smallest valid case, four lines (half a unit box of water); everything else takes its
/// default. Tests append keys to it, which then start on line 5.
inline constexpr char kMinimalCaseYaml[] =
    "numerics: {dx: 0.01}\n"
    "domain: {min: [0, 0], max: [1, 1]}\n"
    "fluid: [{box: {min: [0, 0], max: [0.5, 0.5]}}]\n"
    "time: {end: 1}\n";

/// The bytes of `file` as they are; empty if it cannot be read.
inline std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// `dir`, created empty (whatever was there is removed): a test's scratch folder.
inline std::filesystem::path fresh_directory(const std::filesystem::path& dir) {
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// `text` with its first `from` replaced by `to`. A `from` that is not there fails the test
/// (and leaves `text` as it was).
inline std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// Runs `f` and returns the message of the `E` it throws. If it throws none, the test fails
/// with `if_none` and the result is empty; other exceptions pass through.
template <class E, class F>
std::string message_of(F&& f, const std::string& if_none = "the expected error was not thrown") {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << if_none;
  return {};
}

/// The message of the InputError that loading `yaml` as the file `file` throws, or
/// "(no InputError thrown)" (which no expected message contains).
inline std::string case_error_of(const std::string& yaml, const std::string& file = "case.yaml") {
  try {
    (void)load_case_from_string(yaml, file);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError thrown)";
}

/// A case fragment and a part of the message that loading it must fail with.
struct CaseError {
  std::string yaml, expected;
};

/// Loads `base` + c.yaml as "case.yaml" for every case and expects the InputError's message to
/// contain c.expected.
inline void expect_case_errors(const std::string& base, const std::vector<CaseError>& cases) {
  for (const auto& c : cases) {
    const std::string msg = case_error_of(base + c.yaml);
    EXPECT_NE(msg.find(c.expected), std::string::npos)
        << "got: " << msg << "\nwanted: " << c.expected;
  }
}

}  // namespace porosph::test
