#pragma once
// Case loader: YAML case file -> validated, plain CaseSpec, and back.
//
// The format is documented in docs/case-format.md; the keys, their defaults and numeric ranges
// are declared once in io/case_keys. Every problem is reported as a porosph::InputError whose
// message names the file, the 1-based line and the key path:
//   dambreak.yaml:12: porous[1].porosity: must be in (0, 1], got 1.5

#include <filesystem>
#include <string>

#include "porosph/io/case_spec.hpp"

namespace porosph {

/// Reads and validates a case file. Throws InputError if the file is missing, unreadable,
/// not valid YAML, or describes an invalid case.
CaseSpec load_case(const std::filesystem::path& file);

/// As load_case, from YAML text; `source_name` stands for the file name in messages and is
/// stored as CaseSpec::source_file.
CaseSpec load_case_from_string(const std::string& yaml_text, const std::string& source_name);

/// The fully resolved case (every default filled in) as YAML that load_case_from_string
/// accepts and turns back into the same CaseSpec.
std::string case_to_yaml(const CaseSpec& spec);

}  // namespace porosph
