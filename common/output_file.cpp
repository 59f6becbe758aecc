#include "common/output_file.hpp"

#include <sys/stat.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>

#include "common/error.hpp"

namespace gmp {

OutputFile::OutputFile(const std::string& path) : path_(path) {
  struct stat st {};
  if (path.empty()) throw InputError("the output path is empty");
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw InputError(path + ": the output path is a directory");
  tmp_ = path + ".tmp." + std::to_string(getpid());
  f_ = std::fopen(tmp_.c_str(), "w");
  if (!f_) throw InputError(path + ": cannot write the output file (" + std::strerror(errno) + ")");
}

OutputFile::~OutputFile() {
  if (f_) {
    std::fclose(f_);
    std::remove(tmp_.c_str());
  }
}

void OutputFile::commit() {
  GMP_VERIFY(f_, path_ << ": output file committed twice");
  const bool ok = std::fflush(f_) == 0 && !std::ferror(f_);
  const int closed = std::fclose(f_);
  f_ = nullptr;
  if (!ok || closed != 0 || std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp_.c_str());
    throw Error(path_ + ": writing the output file failed (" + why + ")");
  }
}

}  // namespace gmp
