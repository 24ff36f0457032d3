#include "expose.hpp"

#include "lspi/action_space.hpp"
#include "lspi/chebyshev.hpp"
#include "lspi/compact_kernel.hpp"
#include "lspi/features.hpp"
#include "lspi/gaussian_sum_argmax.hpp"
#include "lspi/kernel.hpp"
#include "lspi/memory_budget.hpp"
#include "lspi/sparsification.hpp"
#include "lspi/td_system.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace lspi::bindings {

namespace {
// The calls every kernel offers, with the argument checks the core leaves to its callers.
template <class K, class Class>
void kernel_calls(Class& c) {
  c.def_property_readonly("dimension", &K::dimension)
      .def("__call__", [](const K& k, ConstVectorRef x, ConstVectorRef y) {
             require_size(x, k.dimension(), "x");
             require_size(y, k.dimension(), "y");
             require_finite(x, "x");
             require_finite(y, "y");
             return k(x, y);
           }, py::arg("x"), py::arg("y"))
      .def("similarities", [](const K& k, ConstMatrixRef points, ConstVectorRef x) {
             if (points.cols() != k.dimension()) throw_invalid("points", "an (n, d) array (one point per row)");
             require_size(x, k.dimension(), "x");
             require_finite(x, "x");
             if (!points.allFinite()) throw_invalid("points", "finite points");
             Vector out(points.rows());
             k.similarities(points, x, out);
             return out;
           }, py::arg("points"), py::arg("x"));
}

template <class K>
void expose_compact_kernel(py::module_& m, const char* name) {
  py::class_<K> c(m, name);
  c.def(py::init<ConstVectorRef, double>(), py::arg("sigma"), py::arg("radius"))
      .def_property_readonly("sigma", &K::sigma)
      .def_property_readonly("radius", &K::radius);
  kernel_calls<K>(c);
}
}  // namespace

void expose_basis(py::module_& m) {
  expose_compact_kernel<WendlandKernel>(m, "WendlandKernel");
  expose_compact_kernel<TaperedGaussianKernel>(m, "TaperedGaussianKernel");

  py::class_<GaussianKernel> gaussian(m, "GaussianKernel");
  gaussian.def(py::init<ConstVectorRef>(), py::arg("sigma")).def_property_readonly("sigma", &GaussianKernel::sigma);
  kernel_calls<GaussianKernel>(gaussian);

  m.def("chebyshev_values", [](double abar, int degree) {
          if (degree < 0) throw_invalid("M", "a non-negative degree");
          Vector out(degree + 1);
          chebyshev_values(abar, out);
          return out;
        }, py::arg("abar"), py::arg("M"));
  m.def("chebyshev_argmax", [](ConstVectorRef c) {
          if (c.size() < 1 || c.size() > kMaxChebyshevDegree + 1)
            throw_invalid("coefficients", "between 1 and " + std::to_string(kMaxChebyshevDegree + 1) + " coefficients");
          require_finite(c, "coefficients");
          return chebyshev_argmax(c);
        }, py::arg("coefficients"));
  m.attr("MAX_CHEBYSHEV_DEGREE") = kMaxChebyshevDegree;
  // The greedy step of continuous-action OKLSPI on its own (gaussian_sum_argmax.hpp), for tests
  // and benchmarks: (action, value) of the maximum found over [low, high].
  m.def("gaussian_sum_argmax", [](ConstVectorRef centres, ConstVectorRef weights, double variance, double low,
                                  double high) {
          require_finite(centres, "centres");
          require_size(weights, centres.size(), "weights");
          require_finite(weights, "weights");
          if (!(variance > 0.0) || !std::isfinite(variance)) throw_invalid("variance", "a positive, finite variance");
          require_finite(low, "low");
          require_finite(high, "high");
          if (!(high > low)) throw_invalid("high", "an upper bound above `low`");
          GaussianSumArgmax argmax;
          argmax.reserve(centres.size());
          const GaussianSumMaximum found = argmax.maximise(centres, weights, variance, low, high);
          return py::make_tuple(found.action, found.value);
        }, py::arg("centres"), py::arg("weights"), py::arg("variance"), py::arg("low"), py::arg("high"));

  py::class_<ActionSpace>(m, "ActionSpace")
      .def_property_readonly("basis_size", &ActionSpace::basis_size)
      .def_property_readonly("is_discrete", &ActionSpace::is_discrete)
      .def_property_readonly("low", &ActionSpace::low)
      .def_property_readonly("high", &ActionSpace::high)
      .def("basis", [](const ActionSpace& s, double a) {
             s.validate(a, "action");
             Vector out(s.basis_size());
             s.basis(a, out);
             return out;
           }, py::arg("action"))
      .def("greedy", [](const ActionSpace& s, ConstVectorRef c) {
             require_size(c, s.basis_size(), "coefficients");
             require_finite(c, "coefficients");
             return s.greedy(c);
           }, py::arg("coefficients"));
  py::class_<ChebyshevActions, ActionSpace>(m, "ChebyshevActions")
      .def(py::init<double, double, int>(), py::arg("low"), py::arg("high"), py::arg("M"))
      .def_property_readonly("M", &ChebyshevActions::degree)
      .def("scale", &ChebyshevActions::scale, py::arg("action"))
      .def("unscale", &ChebyshevActions::unscale, py::arg("abar"));
  py::class_<DiscreteActions, ActionSpace>(m, "DiscreteActions")
      .def(py::init<std::vector<double>>(), py::arg("values"))
      .def_property_readonly("values", &DiscreteActions::values);

  m.def("rbf_grid", &rbf_grid, py::arg("low"), py::arg("high"), py::arg("counts"));
  // The memory budget (memory_budget.hpp), for the Python layer's checks before it builds anything.
  m.def("require_fits_in_memory", [](double bytes, const std::string& argument, const std::string& what) {
          require_fits_in_memory(bytes, argument.c_str(), what);
        }, py::arg("bytes"), py::arg("argument"), py::arg("what"));

  py::class_<SparsificationRule>(m, "SparsificationRule")
      .def_property_readonly("name", &SparsificationRule::name)
      .def_property_readonly("threshold", &SparsificationRule::threshold)
      .def_property_readonly("last_score", &SparsificationRule::last_score)
      .def("admits", [](SparsificationRule& r, ConstVectorRef w) {
             require_finite(w, "similarities");
             return r.admits(w);
           }, py::arg("similarities"))
      .def("added", &SparsificationRule::added, py::arg("similarities"));
  m.def("extrapolate_new_entry", [](ConstVectorRef w, ConstVectorRef a_diagonal, ConstVectorRef b, double p_e,
                                    double beta, Index block) {
          require_finite(w, "similarities");
          if (block < 1) throw_invalid("block", "at least one feature per entry");
          Vector a_new(block), b_new(block);
          std::vector<Index> order;
          extrapolate_new_entry(w, a_diagonal, b, p_e, beta, a_new, b_new, order);
          return py::make_tuple(a_new, b_new);
        }, py::arg("similarities"), py::arg("a_diagonal"), py::arg("b"), py::arg("p_e"), py::arg("beta"),
        py::arg("block"));
  m.def("make_sparsification_rule", &make_sparsification_rule, py::arg("rule"), py::arg("threshold"));
}

}  // namespace lspi::bindings
