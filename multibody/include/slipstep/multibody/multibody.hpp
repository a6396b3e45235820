#pragma once
/// \file
/// slipstep::multibody: planar articulated rigid-body dynamics (issue 7). Umbrella header.

#include "slipstep/multibody/contact.hpp"
#include "slipstep/multibody/data.hpp"
#include "slipstep/multibody/dynamics.hpp"
#include "slipstep/multibody/kinematics.hpp"
#include "slipstep/multibody/model.hpp"
