// Minimal serial-HDF5 reading for the tests: a dataset as a flat row-major array with its shape,
// and scalar attributes. Independent of the runtime's loader.
#pragma once

#include <hdf5.h>

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace gmp::test {

struct Array {
  std::vector<hsize_t> dims;
  std::vector<double> data;
  /// Point p of a [N × r × c] array as an r × c matrix (c = 1 for [N × r]).
  Eigen::MatrixXd at(int p) const {
    const int r = dims.size() > 1 ? dims[1] : 1, c = dims.size() > 2 ? dims[2] : 1;
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = data[(static_cast<size_t>(p) * r + i) * c + j];
    return m;
  }
  int points() const { return static_cast<int>(dims[0]); }
};

class H5Reader {
 public:
  explicit H5Reader(const std::string& path)
      : file_(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {
    if (file_ < 0) throw std::runtime_error("cannot open " + path);
  }
  ~H5Reader() { H5Fclose(file_); }

  bool has(const std::string& name) const {
    return H5Lexists(file_, name.c_str(), H5P_DEFAULT) > 0;
  }

  Array read(const std::string& name) const {
    const hid_t d = H5Dopen2(file_, name.c_str(), H5P_DEFAULT);
    if (d < 0) throw std::runtime_error("no dataset " + name);
    const hid_t s = H5Dget_space(d);
    Array a;
    a.dims.resize(H5Sget_simple_extent_ndims(s));
    H5Sget_simple_extent_dims(s, a.dims.data(), nullptr);
    size_t n = 1;
    for (hsize_t x : a.dims) n *= x;
    a.data.resize(n);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.data.data());
    H5Sclose(s);
    H5Dclose(d);
    return a;
  }

  std::vector<std::string> datasets() const {
    std::vector<std::string> out;
    H5Ovisit(
        file_, H5_INDEX_NAME, H5_ITER_NATIVE,
        [](hid_t, const char* name, const H5O_info_t* info, void* op) -> herr_t {
          if (info->type == H5O_TYPE_DATASET)
            static_cast<std::vector<std::string>*>(op)->push_back("/" + std::string(name));
          return 0;
        },
        &out);
    return out;
  }

  /// The string attribute `name` of the object at path `object` (the root by default).
  std::string string_attribute(const char* name, const char* object = "/") const {
    const hid_t a = H5Aopen_by_name(file_, object, name, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t t = H5Aget_type(a);
    std::string s(H5Tget_size(t), '\0');
    H5Aread(a, t, s.data());
    H5Tclose(t);
    H5Aclose(a);
    return s.c_str();
  }
  double number_attribute(const char* name) const {
    const hid_t a = H5Aopen(file_, name, H5P_DEFAULT);
    double v = 0;
    H5Aread(a, H5T_NATIVE_DOUBLE, &v);
    H5Aclose(a);
    return v;
  }

 private:
  hid_t file_;
};

}  // namespace gmp::test
