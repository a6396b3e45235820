#pragma once
/// \file
/// The executors of the robots under src/robots/, one per folder (private to execution/; the
/// registry lists them, registry.hpp). A new robot adds its folder, its line here and its entry
/// in executors() (registry.cpp).

#include <slipstep/execution/registry.hpp>

namespace slipstep::execution {

[[nodiscard]] const Executor& tamaddoni3Executor();  ///< robots/tamaddoni3/: the 3-link point-foot hopper
[[nodiscard]] const Executor& guo4Executor();        ///< robots/guo4/: the 4-link flat-foot hopper
[[nodiscard]] const Executor& garofalo5Executor();   ///< robots/garofalo5/: the 5-link running biped

}  // namespace slipstep::execution
