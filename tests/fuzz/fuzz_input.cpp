// libFuzzer target: the input-file parser. Any input must either parse or raise gmp::InputError;
// a crash, a sanitizer report, or any other exception is a bug.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/error.hpp"
#include "common/input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const gmp::Input in = gmp::parse_input(text, "fuzz.toml");
    (void)in;
  } catch (const gmp::InputError&) {
    // the expected refusal
  } catch (...) {
    std::abort();  // anything else escaping the parser is a bug
  }
  return 0;
}
