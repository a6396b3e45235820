#include <slipstep/execution/registry.hpp>

#include "robots/robots.hpp"

namespace slipstep::execution {

const std::vector<const Executor*>& executors() {
  static const std::vector<const Executor*> all{&tamaddoni3Executor(), &guo4Executor(), &garofalo5Executor()};
  return all;
}

}  // namespace slipstep::execution
