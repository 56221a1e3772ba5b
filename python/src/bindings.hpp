// The pieces of the Python module, one function per C++ module bound (module.cpp calls them).
// The bindings only convert: every rule and every error message comes from the libraries
// (std::invalid_argument -> ValueError, std::runtime_error -> RuntimeError, same text).
#pragma once

#include <pybind11/pybind11.h>

namespace poise::python {

void bind_hls(pybind11::module_& m);         // poise.hls
void bind_experiment(pybind11::module_& m);  // poise.Scenario, poise.run, data_dir

// Sets the attributes named in `kwargs` on `self` (a bound C++ object), so that configuration
// structs take keyword arguments; an unknown name raises AttributeError.
void set_attributes(pybind11::object self, const pybind11::kwargs& kwargs);

}  // namespace poise::python
