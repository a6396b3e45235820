// slipstep: the command-line front end. The only place (with the service) that knows argv,
// stdin/stdout and exit codes; everything it does goes through the libraries.
#include <exception>
#include <iostream>
#include <memory>
#include <vector>

#include <CLI/CLI.hpp>

#include "cmd_execute.hpp"
#include "cmd_experiment.hpp"
#include "cmd_jump.hpp"
#include "cmd_model.hpp"
#include "cmd_plan.hpp"
#include "cmd_serve.hpp"
#include "cmd_terrain.hpp"
#include "cmd_walk.hpp"
#include "commands.hpp"
#include "json_codec.hpp"

#include <slipstep/terrain/terrain.hpp>

int main(int argc, char** argv) {
  using namespace slipstep::server;
  CLI::App app{"slipstep " SLIPSTEP_VERSION
               ": footstep and foothold planning for hopping and running robots on the "
               "active SLIP (Piovan and Byl). SI units, radians.",
               "slipstep"};
  app.set_version_flag("--version", "slipstep " SLIPSTEP_VERSION);
  app.require_subcommand(1);
  std::vector<std::unique_ptr<Command>> commands;
  commands.push_back(makeJumpCommand(app));
  commands.push_back(makeTerrainCommand(app));
  commands.push_back(makeSegmentCommand(app));
  commands.push_back(makePlanCommand(app));
  commands.push_back(makeServeCommand(app));
  commands.push_back(makeExperimentCommand(app));
  commands.push_back(makeModelCommand(app));
  commands.push_back(makeExecuteCommand(app));
  commands.push_back(makeWalkCommand(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "slipstep: " << e.what() << "\n";
    CLI::App* shown = &app;
    for (auto& c : commands)
      if (c->app()->parsed()) shown = c->app();
    std::cerr << shown->help();
    return kExitUsage;
  }
  try {
    for (auto& c : commands)
      if (c->app()->parsed()) return c->run();
  } catch (const slipstep::terrain::TerrainError& e) {
    std::cerr << "slipstep: invalid terrain: " << e.what() << "\n";
    return kExitUsage;
  } catch (const InputError& e) {
    std::cerr << "slipstep: invalid input: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    std::cerr << "slipstep: invalid input: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::runtime_error& e) {  // I/O: a file that cannot be read or written
    std::cerr << "slipstep: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "slipstep: internal error: " << e.what() << "\n";
    return 3;
  }
  return kExitUsage;
}
