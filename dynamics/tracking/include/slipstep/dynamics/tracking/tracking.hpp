#pragma once
/// \file
/// slipstep::tracking: executors that make articulated hoppers follow SLIP plans (issue 8).
/// Umbrella header.

#include "slipstep/dynamics/tracking/correction.hpp"
#include "slipstep/dynamics/tracking/flight_control.hpp"
#include "slipstep/dynamics/tracking/output_tracking.hpp"
#include "slipstep/dynamics/tracking/stance_control.hpp"
