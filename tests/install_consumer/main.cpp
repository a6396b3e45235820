// Links slipstep::planner from the install tree and evaluates one symmetric jump.
#include <cmath>
#include <cstdio>

#include <slipstep/dynamics/apex_map.hpp>

int main() {
  using namespace slipstep::dynamics;
  const Jump j = symmetricJump(SlipParams{}, ApexState{0.0, 1.3, 2.0}, 1.3, 0.0);
  if (!j.ok() || std::fabs(j.next_apex.y - 1.3) > 1e-12) {
    std::printf("consumer: unexpected jump: %s\n", j.reason.c_str());
    return 1;
  }
  std::printf("consumer: next apex x = %.6f m\n", j.next_apex.x);
  return 0;
}
