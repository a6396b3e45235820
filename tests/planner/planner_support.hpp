#pragma once
// Shared by the planner suites: the paper's SLIP and the bundled terrains.
#include <string>

#include <slipstep/dynamics/slip_params.hpp>
#include <slipstep/io/terrain_json.hpp>

namespace slipstep::planner::test {

/// Piovan and Byl, section VI: k/m = 100 1/s^2, l_k0 = l_act0 = 0.5 m.
inline dynamics::SlipSpec paperSlip() {
  dynamics::SlipSpec s;
  s.k_over_m = 100.0;
  s.l_k0 = 0.5;
  s.l_act0 = 0.5;
  return s;
}

/// A terrain from data/terrains/.
inline terrain::TerrainSpec bundled(const std::string& name) {
  return slipstep::io::loadTerrainFile(std::string(SLIPSTEP_DATA_DIR) + "/terrains/" + name).spec();
}

}  // namespace slipstep::planner::test
