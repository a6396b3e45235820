/// \file
/// `slipstep._slipstep`: the C++ half of the Python package (python/slipstep/). It binds the
/// library's use-case layer, not the CLI: a jump request is read by io::readJumpRequest and
/// answered by io::evaluate and io::jumpResultToJson, exactly as `slipstep jump` and the
/// service's `jump` do, so a Python result is the CLI's document, value for value. Documents
/// cross as JSON text (the Python side turns them into dicts with the standard json module),
/// so there is one reader and one writer of each document, in C++.
///
/// `jumps` is the vectorised map over numpy arrays: one SlipParams, then the closed form per
/// element with the GIL released, into preallocated arrays. An infeasible element is a status
/// code (dynamics::JumpStatus) with NaN in its numbers, never an exception.

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <slipstep/common/field_error.hpp>
#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/dynamics/status.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/json_parse.hpp>

#include "methods.hpp"

namespace py = pybind11;

namespace {

using slipstep::common::FieldError;
namespace io = slipstep::io;
namespace dyn = slipstep::dynamics;

// A request document from its JSON text: strict (duplicate keys refused), an object.
io::Json parseDocument(const std::string& text, const std::string& what) {
  std::istringstream in(text);
  io::Json j = io::parseJsonNoDuplicateKeys<io::Json>(in, what);
  if (!j.is_object()) throw FieldError(what, "must be a JSON object");
  return j;
}

// One jump request (section 7 of the contract) -> its result document, as JSON text.
std::string jumpJson(const std::string& request_text) {
  const io::Json request = parseDocument(request_text, "(request)");
  if (!request.contains("apex")) throw FieldError("apex", "is required");
  if (!request.contains("alpha_td")) throw FieldError("alpha_td", "is required");
  io::JumpRequest req;
  io::readJumpRequest(request, req);
  const dyn::SlipParams slip(req.slip);
  const dyn::Jump jump = io::evaluate(req, slip);
  return io::jumpResultToJson(slip, jump).dump();
}

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// The vectorised map. Every input is a 1-D array of one length n (the Python side broadcasts);
// `l_to` or `alpha_to` is an array of n values or None (then symmetric); a NaN in it takes the
// symmetric jump for that element.
py::dict jumps(const Array& apex_x, const Array& apex_y, const Array& apex_vx, const Array& alpha_td,
               const Array& foothold_height, const py::object& l_to, const py::object& alpha_to,
               const std::string& slip_text) {
  const py::ssize_t n = apex_y.size();
  for (const Array* a : {&apex_x, &apex_vx, &alpha_td, &foothold_height})
    if (a->ndim() != 1 || a->size() != n) throw FieldError("(arrays)", "must be 1-D arrays of one length");
  if (apex_y.ndim() != 1) throw FieldError("(arrays)", "must be 1-D arrays of one length");
  if (!l_to.is_none() && !alpha_to.is_none()) throw FieldError("alpha_to", "give alpha_to or l_to, not both");
  const bool by_l_to = !l_to.is_none(), by_alpha_to = !alpha_to.is_none();
  Array takeoff_choice = by_l_to ? l_to.cast<Array>() : by_alpha_to ? alpha_to.cast<Array>() : Array(0);
  if ((by_l_to || by_alpha_to) && (takeoff_choice.ndim() != 1 || takeoff_choice.size() != n))
    throw FieldError(by_l_to ? "l_to" : "alpha_to", "must be a 1-D array of the apexes' length");
  const dyn::SlipParams slip =
      slip_text.empty() ? dyn::SlipParams(dyn::withPhysicalDefaults(dyn::SlipSpec{}))
                        : io::readSlip(parseDocument(slip_text, "slip"), "slip");

  const char* const names[] = {"next_apex_x", "next_apex_y", "next_apex_vx", "foothold_x", "takeoff_x",
                               "takeoff_y",   "takeoff_vx",  "takeoff_vy",   "alpha_to",   "l_to",
                               "t_stance",    "t_flight",    "actuator_min", "actuator_max"};
  constexpr std::size_t kOut = std::size(names);
  Array out[kOut];
  double* o[kOut];
  for (std::size_t k = 0; k < kOut; ++k) {
    out[k] = Array(n);
    o[k] = out[k].mutable_data();
  }
  py::array_t<std::int8_t> status(n);
  std::int8_t* st = status.mutable_data();
  const double *x = apex_x.data(), *y = apex_y.data(), *vx = apex_vx.data(), *a = alpha_td.data(),
               *h = foothold_height.data(), *c = (by_l_to || by_alpha_to) ? takeoff_choice.data() : nullptr;
  {
    py::gil_scoped_release release;  // the arrays are held by this frame; nothing below touches Python
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    for (py::ssize_t i = 0; i < n; ++i) {
      const dyn::ApexState apex{x[i], y[i], vx[i]};
      const bool chosen = c != nullptr && !std::isnan(c[i]);
      const dyn::Jump j = !chosen   ? dyn::symmetricJump(slip, apex, a[i], h[i])
                          : by_l_to ? dyn::jumpWithLegLengthTo(slip, apex, a[i], h[i], c[i])
                                    : dyn::jumpWithAlphaTo(slip, apex, a[i], h[i], c[i]);
      st[i] = static_cast<std::int8_t>(j.status);
      const bool ok = j.ok();
      const double values[kOut] = {j.next_apex.x,  j.next_apex.y,  j.next_apex.vx, j.touchdown.foothold.x,
                                   j.takeoff.x,    j.takeoff.y,    j.takeoff.vx,   j.takeoff.vy,
                                   j.alpha_to,     j.l_to,         j.t_stance,     j.t_descent + j.t_ascent,
                                   j.actuator.min, j.actuator.max};
      for (std::size_t k = 0; k < kOut; ++k) o[k][i] = ok ? values[k] : kNaN;
    }
  }
  py::dict result;
  for (std::size_t k = 0; k < kOut; ++k) result[names[k]] = out[k];
  result["status"] = status;
  return result;
}

py::list statusNames() {
  py::list names;
  for (int s = 0; s < 64; ++s) {  // toString names every enumerator and says "unknown" past the last
    const std::string_view name = dyn::toString(static_cast<dyn::JumpStatus>(s));
    if (name == "unknown") break;
    names.append(std::string(name));
  }
  return names;
}

}  // namespace

PYBIND11_MODULE(_slipstep, m) {
  m.doc() = "The C++ half of slipstep's Python package (use `import slipstep`).";
  // A field error becomes slipstep.FieldError(message, field, rule), defined in Python.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FieldError& e) {
      py::object cls = py::module_::import("slipstep.errors").attr("FieldError");
      py::object err = cls(e.what(), e.path(), e.rule());
      PyErr_SetObject(cls.ptr(), err.ptr());
    }
  });
  m.def("jump_json", &jumpJson, py::arg("request"),
        "One jump request (JSON text of the contract's jump request) -> its result (JSON text).");
  m.def("jumps", &jumps, py::arg("apex_x"), py::arg("apex_y"), py::arg("apex_vx"), py::arg("alpha_td"),
        py::arg("foothold_height"), py::arg("l_to"), py::arg("alpha_to"), py::arg("slip"),
        "The vectorised closed form over equal-length 1-D arrays (see slipstep.jumps).");
  m.def("status_names", &statusNames, "The jump status names, indexed by status code.");
  slipstep::python::bindMethods(m);
  m.attr("version") = SLIPSTEP_VERSION;
}
