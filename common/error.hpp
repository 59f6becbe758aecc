// Checks with a message, in the MFEM/libROM way.
//
// GMP_VERIFY(cond, msg) is always on and throws gmp::Error naming the failed condition, the
// source location and the message; `msg` may use stream syntax: GMP_VERIFY(n > 0, "n = " << n).
// Executables catch gmp::Error in main and turn it into an exit code; the runtime's C interface
// turns it into a status, so nothing ever aborts the host program.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace gmp {

/// A violated precondition or a failed computation, with a readable message.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad user input (input file, command line): executables exit with code 2 for these.
class InputError : public Error {
 public:
  using Error::Error;
};

}  // namespace gmp

#define GMP_VERIFY(cond, msg)                                                                  \
  do {                                                                                         \
    if (!(cond)) {                                                                             \
      std::ostringstream gmp_verify_os_;                                                       \
      gmp_verify_os_ << msg << " [check '" #cond "' failed at " << __FILE__ << ":" << __LINE__ \
                     << "]";                                                                   \
      throw ::gmp::Error(gmp_verify_os_.str());                                                \
    }                                                                                          \
  } while (0)
