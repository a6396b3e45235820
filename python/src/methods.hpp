#pragma once
/// \file
/// The contract's methods and the Dask campaign pieces, bound into slipstep._slipstep
/// (methods.cpp).

#include <pybind11/pybind11.h>

namespace slipstep::python {

/// Adds segment_json, plan_json, experiment_json, execute_json, view_html, walk_json,
/// campaign_threads_json and the campaign_* functions of the Dask runner to \p m.
void bindMethods(pybind11::module_& m);

}  // namespace slipstep::python
