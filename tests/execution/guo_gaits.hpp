#pragma once
// The stored 4-link gaits (data/gaits/guo4.gaits.json) for the tests that execute or inspect
// Guo gaits: found as `slipstep execute` finds them (beside data/models/guo4.json), so that no
// test but test_guo_library's one cold solve re-optimises a gait. A test whose gait is missing
// from the file fails and says to run scripts/regenerate-gaits.sh.

#include <slipstep/execution/robots/guo4_gait_library.hpp>
#include <slipstep/execution/robots/guo4_gait.hpp>

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/model_json.hpp>

namespace guo_gaits {

inline const std::string& modelFile() {
  static const std::string f = std::string(SLIPSTEP_DATA_DIR) + "/models/guo4.json";
  return f;
}

/// The 4-link model (data/models/guo4.json), loaded once.
inline const slipstep::multibody::Robot& robot() {
  static const slipstep::multibody::Robot m = slipstep::io::loadModelFile(modelFile());
  return m;
}

/// The tests' coarse discretisation of the gait optimisation (so that the suite stays fast):
/// 10 flight and 12 stance intervals, 8 RK4 steps and 4 constraint samples per interval.
inline slipstep::execution::guo4::ShootingOptions coarseOptions() {
  slipstep::execution::guo4::ShootingOptions o;
  o.flight_intervals = 10;
  o.stance_intervals = 12;
  o.substeps = 8;
  o.samples_per_interval = 4;
  o.angle_margin = 3e-3;  // joint ranges are imposed at the samples: keep 0.17 deg in hand
  o.restoration_iterations = 150;
  o.max_evaluations = 200;
  return o;
}

inline std::shared_ptr<const slipstep::execution::guo4::GaitLibrary> library() {
  static const auto lib =
      slipstep::io::loadGaitLibrary(slipstep::io::conventionalGaitLibraryFile(modelFile()), "gaits");
  return lib;
}

// What guo4::optimiseGait(model, params, options) returns, rebuilt from the stored torques (the
// stored gaits of the nominal command are cold optimisations, as here). Missing: a test
// failure, and the gait optimised so that the calling test still checks it.
inline slipstep::execution::guo4::Gait storedGait(const slipstep::multibody::Model& model,
                                                  const slipstep::execution::guo4::GaitParams& params,
                                                  const slipstep::execution::guo4::ShootingOptions& options) {
  using namespace slipstep::execution;
  const guo4::GaitParams nominal;
  EXPECT_TRUE(params.step_length == nominal.step_length && params.step_height == 0.0)
      << "only the nominal command's stored gait is a cold optimisation";
  const std::string key = guo4::gaitKey(model, params, options);
  const guo4::GaitDecisions* d = library()->find(key);
  if (d == nullptr) {
    ADD_FAILURE() << "data/gaits/guo4.gaits.json has no gait '" << key
                  << "' (optimised instead): run scripts/regenerate-gaits.sh";
    return guo4::optimiseGait(model, params, options);
  }
  return guo4::rebuildGait(model, params, options, *d);
}

}  // namespace guo_gaits
