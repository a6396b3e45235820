#pragma once
/// \file
/// slipstep::multibody: planar articulated rigid-body dynamics (issue 7). Umbrella header.

#include "slipstep/dynamics/multibody/contact.hpp"
#include "slipstep/dynamics/multibody/data.hpp"
#include "slipstep/dynamics/multibody/dynamics.hpp"
#include "slipstep/dynamics/multibody/kinematics.hpp"
#include "slipstep/dynamics/multibody/model.hpp"
