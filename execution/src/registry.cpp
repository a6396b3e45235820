#include <slipstep/execution/registry.hpp>

#include "robots/robots.hpp"

namespace slipstep::execution {

const std::vector<const Executor*>& executors() {
#define SLIPSTEP_EXECUTOR_ENTRY(name) &name::executor(),
  static const std::vector<const Executor*> all{SLIPSTEP_ROBOTS(SLIPSTEP_EXECUTOR_ENTRY)};
#undef SLIPSTEP_EXECUTOR_ENTRY
  return all;
}

}  // namespace slipstep::execution
