// libFuzzer target for the case-file loader (docs/reliability.md, "Hardened input").
//
// Contract checked on every input: load_case_from_string either returns a CaseSpec or throws
// InputError whose message starts with the file name and holds no control byte but a tab;
// any other exception, a crash, a hang or a sanitizer report is a bug. An accepted case must
// survive the round trip case_to_yaml -> load -> case_to_yaml unchanged.
// Run with `make fuzz` (clang, ASan + UBSan, seed corpus tests/fuzz/corpus).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "porosph/core/error.hpp"
#include "porosph/io/case_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  porosph::CaseSpec spec;
  try {
    spec = porosph::load_case_from_string(text, "fuzz.yaml");
  } catch (const porosph::InputError& e) {
    // rejected with a message: the expected outcome for most inputs
    const std::string msg = e.what();
    bool readable = msg.rfind("fuzz.yaml", 0) == 0;
    for (const char c : msg) readable = readable && (static_cast<unsigned char>(c) >= 0x20 || c == '\t');
    if (!readable) {
      std::fprintf(stderr, "message does not name the file or quotes control bytes: %s\n",
                   msg.c_str());
      std::abort();
    }
    return 0;
  }
  const std::string once = porosph::case_to_yaml(spec);
  std::string twice;
  try {
    twice = porosph::case_to_yaml(porosph::load_case_from_string(once, "fuzz.yaml"));
  } catch (const porosph::InputError& e) {
    std::fprintf(stderr, "resolved case is rejected: %s\n--- resolved ---\n%s", e.what(),
                 once.c_str());
    std::abort();
  }
  if (twice != once) {
    std::fprintf(stderr, "round trip changed the case\n--- once ---\n%s--- twice ---\n%s",
                 once.c_str(), twice.c_str());
    std::abort();
  }
  return 0;
}
