// Python bindings of ilogmr::core (pybind11): the module `ilogmr`. See src/python/README.md.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "ilogmr/model.hpp"
#include "ilogmr/options.hpp"
#include "protocol/arm_features.hpp"

namespace py = pybind11;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

//! Raised for a Status other than kOk; Python sees ilogmr.StatusError (a RuntimeError).
class StatusError : public std::runtime_error {
 public:
  StatusError(const std::string& what, ilogmr::Status s)
      : std::runtime_error(what + ": " + ilogmr::to_string(s)), status(s) {}
  ilogmr::Status status;
};

//! The Options fields settable as keyword arguments of ilogmr.Options(...), filled at registration.
std::vector<std::string>& option_fields() {
  static std::vector<std::string> fields;
  return fields;
}

//! A 1-D array of exactly n values (a list or an array of any float type; copied if needed).
Array vector_arg(const py::object& o, int n, const char* name) {
  Array a = Array::ensure(o);
  if (!a) throw py::type_error(std::string(name) + " must be a sequence of numbers");
  if (a.ndim() != 1 || a.shape(0) != n) {
    throw py::value_error(std::string(name) + " must have shape (" + std::to_string(n) + ",), got " +
                          std::to_string(a.size()) + " values in " + std::to_string(a.ndim()) + " dimensions");
  }
  return a;
}

//! A 2-D array (rows x n).
Array matrix_arg(const py::object& o, int n, const char* name) {
  Array a = Array::ensure(o);
  if (!a) throw py::type_error(std::string(name) + " must be a 2-D array of numbers");
  if (a.ndim() != 2 || a.shape(1) != n) {
    throw py::value_error(std::string(name) + " must have shape (rows, " + std::to_string(n) + ")");
  }
  return a;
}

//! The Python view of one prediction (copies of the C++ Prediction's used part).
struct PyFraming {
  py::array_t<double> prediction;
  double error = 0.0;
  double goal_spread = -1.0;
  double weight = 0.0;
  double stable_end_rate = 0.0;
  double path_attraction_rate = 0.0;
  int neighbors = 0;
  int em_iterations = 0;
  bool warm_started = false;
  bool ok = false;
};

struct PyPrediction {
  py::array_t<double> mean;
  py::array_t<double> covariance;
  std::vector<PyFraming> framings;
  std::size_t store_size = 0;
  double compute_us = 0.0;
};

//! A new 1-D (cols == 0) or 2-D array holding a copy of rows (x cols) doubles.
//! Every array is made from a shape container: Debian's pybind11 2.10 predates NumPy 2, whose dtype
//! struct moved `elsize`; array_t(count) takes the item size from that struct (0 under NumPy 2:
//! zero strides, every element aliasing the first) while array_t(shape) uses sizeof(double).
py::array_t<double> new_array(py::ssize_t rows, py::ssize_t cols = 0) {
  return cols == 0 ? py::array_t<double>(std::vector<py::ssize_t>{rows})
                   : py::array_t<double>(std::vector<py::ssize_t>{rows, cols});
}

py::array_t<double> copy_array(const double* v, py::ssize_t rows, py::ssize_t cols = 0) {
  py::array_t<double> a = new_array(rows, cols);
  std::copy(v, v + rows * (cols == 0 ? 1 : cols), a.mutable_data());
  return a;
}

PyPrediction to_python(const ilogmr::Prediction& p, int out_dim) {
  PyPrediction r;
  r.mean = copy_array(p.mean.data(), out_dim);
  r.covariance = copy_array(p.covariance.data(), out_dim, out_dim);
  for (int f = 0; f < p.num_framings; ++f) {
    const ilogmr::FramingResult& c = p.framings[f];
    PyFraming pf;
    pf.prediction = copy_array(c.prediction.data(), out_dim);
    pf.error = c.error;
    pf.goal_spread = c.goal_spread;
    pf.weight = c.weight;
    pf.stable_end_rate = c.stable_end_rate;
    pf.path_attraction_rate = c.path_attraction_rate;
    pf.neighbors = c.neighbors;
    pf.em_iterations = c.em_iterations;
    pf.warm_started = c.warm_started;
    pf.ok = c.ok;
    r.framings.push_back(std::move(pf));
  }
  r.store_size = p.store_size;
  r.compute_us = p.compute_us;
  return r;
}

//! ilogmr.Model: the C++ Model plus the locks that keep its threading contract (one writer, one
//! reader at a time) when Python threads call it with the GIL released.
class PyModel {
 public:
  explicit PyModel(const ilogmr::Options& o) : model_(o) {}

  void insert(const py::object& x, const py::object& y, std::int64_t demonstration) {
    const Array xa = vector_arg(x, dims().state_dim, "x");
    const Array ya = vector_arg(y, dims().output_dim, "y");
    std::lock_guard<std::mutex> lock(writer_);
    const ilogmr::Status s = model_.insert(xa.data(), ya.data(), demonstration);
    if (s != ilogmr::Status::kOk) throw StatusError("Model.insert", s);
  }

  std::size_t insert_batch(const py::object& xs, const py::object& ys, std::int64_t demonstration) {
    const Array xa = matrix_arg(xs, dims().state_dim, "X");
    const Array ya = matrix_arg(ys, dims().output_dim, "Y");
    if (xa.shape(0) != ya.shape(0)) {
      throw py::value_error("X and Y must have the same number of rows (got " + std::to_string(xa.shape(0)) + " and " +
                            std::to_string(ya.shape(0)) + ")");
    }
    std::size_t inserted = 0;
    ilogmr::Status s = ilogmr::Status::kOk;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(writer_);
      s = model_.insert_batch(xa.data(), ya.data(), static_cast<std::size_t>(xa.shape(0)), &inserted, demonstration);
    }
    if (s != ilogmr::Status::kOk) {
      throw StatusError(
          "Model.insert_batch (" + std::to_string(inserted) + " of " + std::to_string(xa.shape(0)) + " rows stored)",
          s);
    }
    return inserted;
  }

  PyPrediction predict(const py::object& x) {
    const Array xa = vector_arg(x, dims().state_dim, "x");
    ilogmr::Status s = ilogmr::Status::kOk;
    ilogmr::Prediction p;  // this call's own: another thread may predict as soon as the lock is released
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(reader_);
      s = model_.predict(xa.data(), p);
    }
    if (s != ilogmr::Status::kOk) throw StatusError("Model.predict", s);
    return to_python(p, dims().output_dim);
  }

  //! The means of predict() at each row of X, in order (rows x output_dim).
  py::array_t<double> predict_batch(const py::object& xs) {
    const Array xa = matrix_arg(xs, dims().state_dim, "X");
    const py::ssize_t rows = xa.shape(0);
    const int out_dim = dims().output_dim;
    py::array_t<double> means = new_array(rows, out_dim);
    double* m = means.mutable_data();
    const double* x = xa.data();
    py::ssize_t failed = -1;
    ilogmr::Status s = ilogmr::Status::kOk;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(reader_);
      ilogmr::Prediction p;
      for (py::ssize_t r = 0; r < rows && failed < 0; ++r) {
        s = model_.predict(x + r * dims().state_dim, p);
        if (s != ilogmr::Status::kOk) failed = r;
        for (int i = 0; i < out_dim; ++i) m[r * out_dim + i] = p.mean[i];
      }
    }
    if (failed >= 0) throw StatusError("Model.predict_batch (row " + std::to_string(failed) + ")", s);
    return means;
  }

  std::size_t size() const { return model_.size(); }
  const ilogmr::Options& options() const { return model_.options(); }
  std::vector<std::vector<int>> framings() const { return model_.framings(); }

  py::tuple statistics() {
    const int n = dims().state_dim + dims().output_dim;
    py::array_t<double> mean = new_array(n);
    py::array_t<double> stddev = new_array(n);
    std::lock_guard<std::mutex> lock(writer_);
    model_.statistics(mean.mutable_data(), stddev.mutable_data());
    return py::make_tuple(mean, stddev);
  }

  void reset_warm_start() {
    std::lock_guard<std::mutex> lock(reader_);
    model_.reset_warm_start();
  }

 private:
  const ilogmr::Options& dims() const { return model_.options(); }

  ilogmr::Model model_;
  std::mutex writer_;
  std::mutex reader_;
};

std::string options_repr(const ilogmr::Options& o) {
  return "ilogmr.Options(state_dim=" + std::to_string(o.state_dim) + ", output_dim=" + std::to_string(o.output_dim) +
         ", num_neighbors=" + std::to_string(o.num_neighbors) + ", num_components=" + std::to_string(o.num_components) +
         ", ...)";
}

template <typename T>
void field(py::class_<ilogmr::Options>& cls, const char* name, T ilogmr::Options::*member, const char* doc) {
  cls.def_readwrite(name, member, doc);
  option_fields().push_back(name);
}

void bind_options(py::module_& m) {
  py::enum_<ilogmr::Conditioning>(m, "Conditioning", "Input block of each framing's GMR (ilogmr::Conditioning)")
      .value("ALL_DIMS", ilogmr::Conditioning::kAllDims, "E[y | x], all state dimensions (the paper)")
      .value("FRAMING_OWN_DIMS", ilogmr::Conditioning::kFramingOwnDims,
             "E[y | x_f'], the framing's dimensions not shared by every framing (default)");

  py::class_<ilogmr::Options> cls(m, "Options",
                                  "ilogmr::Options: keyword arguments named like the C++ fields, e.g. "
                                  "Options(state_dim=2, output_dim=2, num_neighbors=100)");
  field(cls, "state_dim", &ilogmr::Options::state_dim, "dimensions of x (no default)");
  field(cls, "output_dim", &ilogmr::Options::output_dim, "dimensions of y (no default)");
  field(cls, "num_neighbors", &ilogmr::Options::num_neighbors, "N, local points per framing");
  field(cls, "num_components", &ilogmr::Options::num_components, "M, Gaussians per local mixture");
  field(cls, "framings", &ilogmr::Options::framings, "lists of state-dimension indices (empty: all)");
  field(cls, "em_max_iterations", &ilogmr::Options::em_max_iterations, "EM cap from k-means++");
  field(cls, "em_max_iterations_warm", &ilogmr::Options::em_max_iterations_warm, "EM cap from a warm start");
  field(cls, "em_tolerance", &ilogmr::Options::em_tolerance, "EM stop: log-likelihood gain per point");
  field(cls, "kmeans_iterations", &ilogmr::Options::kmeans_iterations, "Lloyd iterations after k-means++");
  field(cls, "covariance_regularization", &ilogmr::Options::covariance_regularization, "ridge, standardized units");
  field(cls, "conditioning", &ilogmr::Options::conditioning, "ilogmr.Conditioning");
  field(cls, "warm_start", &ilogmr::Options::warm_start, "start EM from the previous mixture");
  field(cls, "seed", &ilogmr::Options::seed, "k-means++ seed");
  field(cls, "framing_error_memory", &ilogmr::Options::framing_error_memory, "predictions averaged in E_f");
  field(cls, "framing_error_every", &ilogmr::Options::framing_error_every, "E_f at every this-many-th local point");
  field(cls, "framing_error_floor", &ilogmr::Options::framing_error_floor, "w_f = (1 / (floor + E_f))^power");
  field(cls, "framing_weight_power", &ilogmr::Options::framing_weight_power, "the power of w_f");
  field(cls, "goal_consistency", &ilogmr::Options::goal_consistency, "weigh framings by their demonstrations' goals");
  field(cls, "framing_goal_floor", &ilogmr::Options::framing_goal_floor,
        "floor of the goal spread, in its unit (the RMS standard deviation of the framings' conditioning dimensions)");
  field(cls, "stable_end", &ilogmr::Options::stable_end, "approach the local demonstrations' goal as they do");
  field(cls, "path_attraction", &ilogmr::Options::path_attraction,
        "pull each framing's prediction across its direction toward the nearest demonstrated path");
  field(cls, "bounded_extrapolation", &ilogmr::Options::bounded_extrapolation,
        "each component's regression at the query no farther out than its 95 % ellipsoid");
  field(cls, "state_unit", &ilogmr::Options::state_unit,
        "every state dimension standardized by this fixed scale, raw units; 0: the data's per dimension");
  field(cls, "output_unit", &ilogmr::Options::output_unit,
        "every output dimension standardized by this fixed scale, raw units; 0: the data's per dimension");
  field(cls, "local_speed_cap", &ilogmr::Options::local_speed_cap,
        "each framing's prediction at most as fast as its fastest local sample");
  field(cls, "context_radius", &ilogmr::Options::context_radius, "context gate of the local sets, raw units; 0: off");
  field(cls, "capacity", &ilogmr::Options::capacity, "most samples stored");
  field(cls, "brute_force_tail", &ilogmr::Options::brute_force_tail, "newest samples scanned before a rebuild");
  field(cls, "compute_single_framing_error", &ilogmr::Options::compute_single_framing_error,
        "compute E_f with a single framing");
  cls.def(py::init([](const py::kwargs& kwargs) {
            auto o = std::make_unique<ilogmr::Options>();
            py::object self = py::cast(o.get(), py::return_value_policy::reference);
            for (const auto& item : kwargs) {
              const std::string key = py::str(item.first);
              const auto& names = option_fields();
              if (std::find(names.begin(), names.end(), key) == names.end()) {
                throw py::type_error("ilogmr.Options: no field '" + key + "'");
              }
              self.attr(key.c_str()) = item.second;
            }
            return o;
          }),
          "Options(**fields): the C++ defaults, then the given fields");
  cls.def("validate", &ilogmr::Options::validate, "raises ValueError with the broken constraint");
  cls.def("effective_framings", &ilogmr::Options::effective_framings);
  cls.def("__repr__", &options_repr);
  cls.def_property_readonly_static("fields", [](const py::object&) { return option_fields(); });
}

void bind_model(py::module_& m) {
  py::class_<PyFraming>(m, "FramingResult", "one framing's part of a prediction (ilogmr::FramingResult)")
      .def_readonly("prediction", &PyFraming::prediction, "y_f(x), output units")
      .def_readonly("error", &PyFraming::error, "E_f [rad] (-1: not computed)")
      .def_readonly("goal_spread", &PyFraming::goal_spread, "s_f, the spread of the local goals (-1: not computed)")
      .def_readonly("weight", &PyFraming::weight, "normalised weight")
      .def_readonly("stable_end_rate", &PyFraming::stable_end_rate, "[1/s] the stable end's rate (0: none)")
      .def_readonly("path_attraction_rate", &PyFraming::path_attraction_rate,
                    "[1/s] the path attraction's rate (0: none)")
      .def_readonly("neighbors", &PyFraming::neighbors)
      .def_readonly("em_iterations", &PyFraming::em_iterations)
      .def_readonly("warm_started", &PyFraming::warm_started)
      .def_readonly("ok", &PyFraming::ok);
  py::class_<PyPrediction>(m, "Prediction", "result of Model.predict (ilogmr::Prediction)")
      .def_readonly("mean", &PyPrediction::mean, "blended E[y|x], shape (output_dim,)")
      .def_readonly("covariance", &PyPrediction::covariance, "blended Cov[y|x], shape (output_dim, output_dim)")
      .def_readonly("framings", &PyPrediction::framings, "list of FramingResult")
      .def_readonly("store_size", &PyPrediction::store_size)
      .def_readonly("compute_us", &PyPrediction::compute_us);
  py::class_<PyModel>(m, "Model", "ilogmr::Model: insert samples any time, predict at a state")
      .def(py::init<const ilogmr::Options&>(), py::arg("options"), "validates the options (ValueError)")
      .def("insert", &PyModel::insert, py::arg("x"), py::arg("y"), py::arg("demonstration") = 0,
           "stores one sample of a demonstration (an id shared by its samples)")
      .def("insert_batch", &PyModel::insert_batch, py::arg("X"), py::arg("Y"), py::arg("demonstration") = 0,
           "stores rows of X (n, state_dim) and Y (n, output_dim); returns the count stored (GIL released)")
      .def("predict", &PyModel::predict, py::arg("x"), "Prediction at x (GIL released)")
      .def("predict_batch", &PyModel::predict_batch, py::arg("X"),
           "means of predict() at each row of X, in order, shape (n, output_dim) (GIL released)")
      .def("reset_warm_start", &PyModel::reset_warm_start)
      .def("statistics", &PyModel::statistics, "(mean, stddev) of x then y over the stored samples")
      .def_property_readonly("options", &PyModel::options, py::return_value_policy::copy)
      .def_property_readonly("framings", &PyModel::framings)
      .def("__len__", &PyModel::size);
}

}  // namespace

PYBIND11_MODULE(ilogmr, m) {
  m.doc() = "ILO-GMR (incremental local online Gaussian mixture regression): the C++ core, ilogmr::core";
  m.attr("__version__") = ILOGMR_VERSION;
  static py::exception<StatusError> status_error(m, "StatusError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const StatusError& e) {
      status_error(e.what());
    }
  });
  bind_options(m);
  bind_model(m);
  m.def("arm_options", &ilogmr::arm::model_options,
        "the arm's Options (ilogmr::arm::model_options: 8-D state, the paper's three framings, the "
        "controller's defaults)");
  m.def(
      "arm_state",
      [](const std::array<double, 2>& hand, const std::array<double, 2>& start, const std::array<double, 2>& object) {
        return ilogmr::arm::make_state(hand.data(), start.data(), object.data());
      },
      py::arg("hand"), py::arg("start"), py::arg("object"),
      "the arm's 8-D state (ilogmr::arm::make_state): hand - start, hand, hand - object, object");
}
