#pragma once
/// \file
/// slipstep::tracking: executors that make articulated hoppers follow SLIP plans (issue 8).
/// Umbrella header.

#include "slipstep/execution/control/correction.hpp"
#include "slipstep/execution/control/flight_control.hpp"
#include "slipstep/execution/control/output_tracking.hpp"
#include "slipstep/execution/control/stance_control.hpp"
