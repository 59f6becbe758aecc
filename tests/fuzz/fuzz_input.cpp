// libFuzzer target: the input-file parser. A mechanism input must parse and build its model (when
// small: at most 64 elements in all) or raise gmp::InputError. A crash, a sanitizer report, or any
// other exception is a bug.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/error.hpp"
#include "common/mechanism/mechanism_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const gmp::MechanismSpec spec = gmp::parse_mechanism(text, "fuzz.toml");
    long elements = 0;
    for (const gmp::BodySpec& b : spec.bodies) elements += b.section.elements;
    if (elements <= 64) gmp::Mechanism model(spec);
  } catch (const gmp::InputError&) {
    // the expected refusal
  } catch (...) {
    std::abort();  // anything else escaping the parser is a bug
  }
  return 0;
}
