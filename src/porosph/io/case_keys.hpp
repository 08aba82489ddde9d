#pragma once
// The registry of every case-file key: the one place a key is declared.
//
// docs/case-format.md lists every path of this registry (a test checks it), and the loader
// (io/case_loader) derives from it which keys a map may hold and the numeric range it enforces,
// so the documentation, the unknown-key check and the range checks cannot drift apart.
//
// Paths are dotted; `[]` stands for any item of a list: `fluid[].box.min`,
// `numerics.ppe.tolerance`. Maps and lists are entries too (`numerics.ppe`, `fluid`).

#include <string>
#include <vector>

namespace porosph {

struct CaseKeyDoc {
  std::string path;           ///< e.g. "porous[].d50"
  std::string type;           ///< "real", "integer", "bool", "string", "choice", "[real, real]",
                              ///< "map", "list of maps", "list of [real, real]", "list of strings"
  std::string unit;           ///< SI unit, "-" when dimensionless or not a quantity
  std::string default_value;  ///< as YAML text; "required" when the key must be given
  std::string description;    ///< one sentence
  /// Allowed values. For real/integer keys one of "(a, b]"-style intervals, "> a", ">= a",
  /// "< a", "<= a", or "" (any finite value); the loader enforces it. For choices the allowed
  /// names, comma separated; the loader checks that its own table agrees. Otherwise prose.
  std::string range;
};

/// Every key of the case format, parents before their children.
const std::vector<CaseKeyDoc>& case_key_docs();

/// The entry for `path` (with `[]` for list indices), or nullptr.
const CaseKeyDoc* find_case_key(const std::string& path);

/// Names of the keys a map at `parent` may hold ("" is the top level; "fluid[]" a fluid item).
std::vector<std::string> case_key_children(const std::string& parent);

/// `path` with every list index replaced by `[]`: "fluid[2].box.min" -> "fluid[].box.min".
std::string normalize_key_path(const std::string& path);

}  // namespace porosph
