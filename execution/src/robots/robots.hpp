#pragma once
/// \file
/// The robots the executors drive, one folder each under src/robots/ (private to execution/).
/// SLIPSTEP_ROBOTS is the registry: one line per robot, in the order executors() lists them.
/// A line X(NAME) declares NAME::executor(), which robots/NAME/ defines, and puts it in
/// executors() (registry.cpp). Adding a robot is its folder plus its line here (README,
/// "Adding a robot").

#include <slipstep/execution/registry.hpp>

// clang-format off
#define SLIPSTEP_ROBOTS(X) \
  X(tamaddoni3)   /* robots/tamaddoni3/: the 3-link point-foot hopper (Tamaddoni) */ \
  X(guo4)         /* robots/guo4/: the 4-link flat-foot hopper (Guo) */               \
  X(garofalo5)    /* robots/garofalo5/: the 5-link running biped (Garofalo) */
// clang-format on

namespace slipstep::execution {

#define SLIPSTEP_DECLARE_EXECUTOR(name) \
  namespace name {                      \
  [[nodiscard]] const Executor& executor(); \
  }
SLIPSTEP_ROBOTS(SLIPSTEP_DECLARE_EXECUTOR)
#undef SLIPSTEP_DECLARE_EXECUTOR

}  // namespace slipstep::execution
