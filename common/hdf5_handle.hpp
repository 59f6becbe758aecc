// HDF5 identifiers owned by RAII, and HDF5's own account of a failure. Header-only, so the
// runtime (serial HDF5) and the builder (parallel HDF5) use the same class with their own library.
//
//   h5::Handle file(H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
//   if (!file.ok()) throw ...(path + ": " + h5::error_stack());
//
// Every identifier a function opens is held by a Handle, so it is closed on every path,
// exceptions included; an identifier left open keeps the library from shutting down cleanly
// ("HDF5: infinite loop closing library").
#pragma once

#include <hdf5.h>

#include <string>

namespace gmp::h5 {

/// An HDF5 identifier closed on scope exit (if valid).
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  operator hid_t() const { return id_; }
  bool ok() const { return id_ >= 0; }
  /// Closes now; false if HDF5 reported a failure (e.g. a file whose final flush failed).
  bool reset() {
    const bool good = id_ < 0 || close_(id_) >= 0;
    id_ = -1;
    return good;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// Switches HDF5's automatic error printing off for the lifetime of the object (restored on
/// exit), so failures reach the caller as statuses and messages instead of a stack dump on stderr.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// The descriptions on HDF5's current error stack, outermost first, joined by "; " (e.g.
/// "unable to open file; unable to lock the file; ... Resource temporarily unavailable"), or
/// "no HDF5 error recorded".
inline std::string error_stack() {
  std::string out;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        auto& s = *static_cast<std::string*>(data);
        if (e->desc && *e->desc) {
          if (s.find(e->desc) == std::string::npos)
            s += (s.empty() ? "" : "; ") + std::string(e->desc);
        }
        return 0;
      },
      &out);
  return out.empty() ? "no HDF5 error recorded" : out;
}

}  // namespace gmp::h5
