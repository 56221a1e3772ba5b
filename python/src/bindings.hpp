// The pieces of the Python module, one function per C++ module bound (module.cpp calls them).
// The bindings only convert: every rule and every error message comes from the libraries
// (std::invalid_argument -> ValueError, std::runtime_error -> RuntimeError, same text).
#pragma once

#include <pybind11/pybind11.h>

#include <vector>

namespace poise::experiment {
struct RunResult;
struct Summary;
struct TickSample;
}  // namespace poise::experiment

namespace poise::python {

void bind_hls(pybind11::module_& m);         // poise.hls
void bind_experiment(pybind11::module_& m);  // poise.Scenario, poise.run, data_dir
void bind_control(pybind11::module_& m);     // poise.ClosedLoop, Model, Simulator

// Shared by run() and ClosedLoop (experiment.cpp):
// one numpy column per TickSample field: (ticks,) for scalars, (ticks, 3) for vectors;
pybind11::dict tick_columns(const std::vector<experiment::TickSample>& ticks);
// summary.json's content as Python objects (the same JSON, so the same keys and values);
pybind11::object summary_object(const experiment::Summary& summary);
// (summary, log, summary_path or None, log_path or None).
pybind11::tuple run_tuple(const experiment::RunResult& result);

// Sets the attributes named in `kwargs` on `self` (a bound C++ object), so that configuration
// structs take keyword arguments; an unknown name raises AttributeError.
void set_attributes(pybind11::object self, const pybind11::kwargs& kwargs);

}  // namespace poise::python
