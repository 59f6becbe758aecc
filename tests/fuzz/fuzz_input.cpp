// libFuzzer target: the input-file parsers. A slider-beam input must parse or raise
// gmp::InputError; a mechanism input (with [bodies]) must parse and build its model (when small:
// at most 64 elements in all) or raise gmp::InputError. A crash, a sanitizer report, or any
// other exception is a bug.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/error.hpp"
#include "common/input.hpp"
#include "common/mechanism/mechanism_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    if (gmp::is_mechanism_input(text, "fuzz.toml")) {
      const gmp::MechanismSpec spec = gmp::parse_mechanism(text, "fuzz.toml");
      long elements = 0;
      for (const gmp::BodySpec& b : spec.bodies) elements += b.section.elements;
      if (elements <= 64) gmp::Mechanism model(spec);
    } else {
      const gmp::Input in = gmp::parse_input(text, "fuzz.toml");
      (void)in;
    }
  } catch (const gmp::InputError&) {
    // the expected refusal
  } catch (...) {
    std::abort();  // anything else escaping the parser is a bug
  }
  return 0;
}
