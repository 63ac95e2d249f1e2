#pragma once
// An owning HDF5 identifier, for the HDF5 code of io (run logs) and of the layers above it
// (campaign tables).
#include <hdf5.h>

namespace spacehil::io::detail {

// Closes an HDF5 id of any kind when it goes out of scope.
class Id {
 public:
  explicit Id(hid_t id = -1) noexcept : id_(id) {}
  ~Id() { reset(); }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  hid_t get() const noexcept { return id_; }
  bool ok() const noexcept { return id_ >= 0; }
  hid_t release() noexcept {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }
  void reset() noexcept {
    if (id_ >= 0) {
      switch (H5Iget_type(id_)) {
        case H5I_FILE: H5Fclose(id_); break;
        case H5I_DATASET: H5Dclose(id_); break;
        case H5I_DATASPACE: H5Sclose(id_); break;
        case H5I_DATATYPE: H5Tclose(id_); break;
        case H5I_ATTR: H5Aclose(id_); break;
        case H5I_GENPROP_LST: H5Pclose(id_); break;
        case H5I_GROUP: H5Gclose(id_); break;
        default: break;
      }
    }
    id_ = -1;
  }

 private:
  hid_t id_;
};

}  // namespace spacehil::io::detail
