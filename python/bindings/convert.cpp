#include "convert.hpp"

#include <sstream>

namespace vcpflight::bindings {

namespace {
std::string expected_shape(long rows, long cols) {
  if (rows == -2 && cols == -1) return "(n,)";
  if (rows == -2 && cols == -2) return "(n, m)";
  if (rows == -2) return "(n, " + std::to_string(cols) + ")";
  if (cols == -1) return "(" + std::to_string(rows) + ",)";
  return "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")";
}
std::string shape_of(const py::array& a) {
  std::ostringstream os;
  os << '(';
  for (py::ssize_t i = 0; i < a.ndim(); ++i) os << (i ? ", " : "") << a.shape(i);
  if (a.ndim() == 1) os << ',';
  os << ')';
  return os.str();
}
std::string type_name(py::handle obj) { return py::str(py::type::handle_of(obj).attr("__name__")); }
}  // namespace

DoubleArray as_array(py::handle obj, const char* name, long rows, long cols) {
  const std::string what = std::string(name) + " must be a real array of shape " + expected_shape(rows, cols);
  if (obj.is_none()) throw py::type_error(what + ", got None");
  py::array arr;
  if (py::isinstance<py::array>(obj)) {
    arr = py::reinterpret_borrow<py::array>(obj);
  } else {
    try {
      arr = py::module_::import("numpy").attr("asarray")(obj);
    } catch (py::error_already_set&) {
      throw py::type_error(what + ", got an object of type " + type_name(obj));
    }
  }
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(what + ", got " + (py::isinstance<py::array>(obj) ? "an array" : "a " + type_name(obj)) +
                         " of dtype " + std::string(py::str(arr.dtype())));
  bool ok;
  if (rows == -2 && cols == -1)
    ok = arr.ndim() == 1;
  else if (rows == -2 && cols == -2)
    ok = arr.ndim() == 2;
  else if (rows == -2)
    ok = arr.ndim() == 2 && arr.shape(1) == cols;
  else if (cols == -1)
    ok = arr.ndim() == 1 && arr.shape(0) == rows;
  else
    ok = arr.ndim() == 2 && arr.shape(0) == rows && arr.shape(1) == cols;
  if (!ok) throw py::value_error(what + ", got shape " + shape_of(arr));
  return DoubleArray::ensure(arr);
}

std::vector<double> to_vector(py::handle obj, const char* name) {
  const auto a = as_array(obj, name, -2, -1);
  return std::vector<double>(a.data(), a.data() + a.shape(0));
}

std::vector<Eigen::Vector3d> to_vec3_rows(py::handle obj, const char* name) {
  const auto a = as_array(obj, name, -2, 3);
  std::vector<Eigen::Vector3d> out(static_cast<std::size_t>(a.shape(0)));
  const double* d = a.data();
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Eigen::Vector3d(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
  return out;
}

Eigen::MatrixXd to_matrix(py::handle obj, const char* name) {
  const auto a = as_array(obj, name, -2, -2);
  Eigen::MatrixXd out(a.shape(0), a.shape(1));
  const double* d = a.data();
  for (Eigen::Index i = 0; i < out.rows(); ++i)
    for (Eigen::Index j = 0; j < out.cols(); ++j) out(i, j) = d[i * out.cols() + j];
  return out;
}

}  // namespace vcpflight::bindings
