// Output files that appear only when complete: written under a temporary name in the target's
// folder and renamed onto the final name by commit(). A run that fails (or throws) before commit()
// leaves nothing at the final name, and an existing file there stays as it was.
#pragma once

#include <cstdio>
#include <string>

namespace gmp {

class OutputFile {
 public:
  /// Opens "<path>.tmp.<pid>" for writing. @throws gmp::InputError if that is not possible
  /// (missing folder, no permission, path is a directory), naming the path.
  explicit OutputFile(const std::string& path);
  ~OutputFile();  ///< removes the temporary file unless committed
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::FILE* stream() { return f_; }
  /// Flushes, closes and renames onto the final path. @throws gmp::Error on I/O failure.
  void commit();

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
};

}  // namespace gmp
