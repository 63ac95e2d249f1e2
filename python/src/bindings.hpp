#pragma once
// Shared by the translation units of the _spacehil extension: argument conversion with the
// size checks the core leaves to its callers (Eigen does not check sizes in a release build),
// and the owners that keep a model alive for the objects that hold references into it.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "spacehil/model/data.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil::python {

namespace py = pybind11;

using RefVec = Eigen::Ref<const Eigen::VectorXd>;
using RefMat = Eigen::Ref<const Eigen::MatrixXd>;

// An array argument: a float64 C-order numpy array is used in place (checked, not passed through
// numpy's conversion), anything else numpy converts is converted once. The per-call overhead
// matters (docs/performance.md), and this is its largest part after pybind11's dispatch.
struct Arr {
  py::object keep;  // the array (borrowed or converted)
  const double* ptr = nullptr;
  py::ssize_t dims = 0, rows = 0;
  const double* data() const { return ptr; }
  py::ssize_t ndim() const { return dims; }
  py::ssize_t shape(int) const { return rows; }
};
using OptArr = std::optional<Arr>;

}  // namespace spacehil::python

namespace pybind11::detail {
template <>
struct type_caster<spacehil::python::Arr> {
  PYBIND11_TYPE_CASTER(spacehil::python::Arr, const_name("numpy.ndarray[numpy.float64]"));
  bool load(handle src, bool convert) {
    if (array_t<double, array::c_style>::check_(src)) {
      set(reinterpret_borrow<array>(src));
      return true;
    }
    if (!convert) return false;
    auto a = array_t<double, array::c_style | array::forcecast>::ensure(src);
    if (!a) {
      PyErr_Clear();
      return false;
    }
    set(a);
    return true;
  }
  static handle cast(const spacehil::python::Arr& v, return_value_policy, handle) {
    return v.keep.inc_ref();
  }

 private:
  void set(const array& a) {
    value.keep = a;
    value.ptr = static_cast<const double*>(a.data());
    value.dims = a.ndim();
    value.rows = a.ndim() > 0 ? a.shape(0) : 0;
  }
};
}  // namespace pybind11::detail

namespace spacehil::python {

// Python's ValueError with the argument's name, like the CLI's messages.
inline void check_size(const char* name, Eigen::Index got, Eigen::Index want) {
  if (got != want)
    throw py::value_error(std::string(name) + ": expected " + std::to_string(want) +
                          " values, got " + std::to_string(got));
}

template <class Out>
inline Out sized(const char* name, const RefVec& v, Eigen::Index want) {
  check_size(name, v.size(), want);
  return Out(v);
}

inline Vector3d vec3(const char* name, const RefVec& v) { return sized<Vector3d>(name, v, 3); }

// The values of a 1-D array of `want` entries.
inline Eigen::Map<const Eigen::VectorXd> values(const char* name, const Arr& a, Eigen::Index want) {
  if (a.ndim() != 1) {
    throw py::value_error(std::string(name) + ": expected a 1-D array of " + std::to_string(want) +
                          " values, got " + std::to_string(a.ndim()) + " dimensions");
  }
  check_size(name, static_cast<Eigen::Index>(a.shape(0)), want);
  return Eigen::Map<const Eigen::VectorXd>(a.data(), want);
}

// Satellite pose from r_s_ine (none: the origin) and ZYX angles Theta_s_ine [rad] (none: aligned).
inline SatellitePose pose_of(const OptArr& r_s_ine, const OptArr& Theta_s_ine) {
  SatellitePose p;
  if (r_s_ine) p.r_s_ine = values("r_s_ine", *r_s_ine, 3);
  if (Theta_s_ine) p.R_ine_sat = matrix_from_euler_zyx(Vector3d(values("Theta_s_ine", *Theta_s_ine, 3)));
  return p;
}

// New numpy arrays (C order) holding a copy of an Eigen vector or matrix: one allocation.
template <class V>
py::array_t<double> out_vector(const V& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  Eigen::Map<Eigen::VectorXd>(a.mutable_data(), v.size()) = v;
  return a;
}
template <class M>
py::array_t<double> out_matrix(const M& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      a.mutable_data(), m.rows(), m.cols()) = m;
  return a;
}

inline Matrix3d mat3(const char* name, const RefMat& m) {
  if (m.rows() != 3 || m.cols() != 3)
    throw py::value_error(std::string(name) + ": expected a 3x3 matrix, got " +
                          std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  return Matrix3d(m);
}

// A std::vector handed to numpy without a copy: the array owns it through a capsule.
inline py::array_t<double> to_numpy(std::vector<double>&& v) {
  auto* owned = new std::vector<double>(std::move(v));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  return py::array_t<double>({static_cast<py::ssize_t>(owned->size())}, {sizeof(double)},
                             owned->data(), free_when_done);
}

// An Eigen matrix handed to numpy without a copy (column-major strides).
inline py::array_t<double> to_numpy(Eigen::MatrixXd&& m) {
  auto* owned = new Eigen::MatrixXd(std::move(m));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<Eigen::MatrixXd*>(p); });
  return py::array_t<double>(
      {static_cast<py::ssize_t>(owned->rows()), static_cast<py::ssize_t>(owned->cols())},
      {static_cast<py::ssize_t>(sizeof(double)),
       static_cast<py::ssize_t>(sizeof(double) * static_cast<std::size_t>(owned->rows()))},
      owned->data(), free_when_done);
}

// A loaded scenario, shared by the objects built from it (the plant, the controller and the
// robots keep references to its model).
struct ScenarioHandle {
  std::shared_ptr<Scenario> sc;
};

void bind_models(py::module_& m);
void bind_loop(py::module_& m);
void bind_data(py::module_& m);

}  // namespace spacehil::python
