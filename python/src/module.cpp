// The extension behind the `poise` package (python/poise/__init__.py re-exports it).
#include "bindings.hpp"

namespace poise::python {

void set_attributes(pybind11::object self, const pybind11::kwargs& kwargs) {
  for (const auto& [name, value] : kwargs)
    pybind11::setattr(self, name, value);
}

}  // namespace poise::python

PYBIND11_MODULE(_poise, m) {
  m.doc() = "Poise: whole-body humanoid controller with long-term balance constraints";
  pybind11::module_ hls = m.def_submodule("hls", "Hierarchical least-squares solver (docs/hls.md)");
  poise::python::bind_hls(hls);
  poise::python::bind_experiment(m);
  poise::python::bind_control(m);
}
