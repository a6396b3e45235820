// slipstep_gaits: the maintenance tool behind scripts/regenerate-gaits.sh. Optimises Guo 4-link
// gaits from scratch (no stored library is read) the way `slipstep execute` does, and writes
// every gait it solved as a `slipstep.gaits/1` library (data/gaits/README.md). Not installed.
//
// The gaits of a plan are known only by executing it: each step's step length is measured from
// the foothold the previous step achieved in simulation. So plans are executed (as `execute`
// does, corrections on) and explicit commands are solved besides.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <slipstep/io/model_json.hpp>
#include <slipstep/execution/robots/guo4.hpp>
#include <slipstep/terrain/terrain.hpp>

#include "commands.hpp"
#include "jobs/jobs.hpp"
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/gait_codec.hpp>

namespace {

using namespace slipstep;
using common::FieldError;

execution::guo4::Command parseCommand(const std::string& text) {
  execution::guo4::Command c;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &c.step_length, &c.step_height, &c.speed, &tail) != 3)
    throw FieldError("--command", "must be LS,H,VX (step length m, step height m, speed m/s), got '" + text + "'");
  return c;
}

int run(const std::string& model_file, const std::vector<std::string>& plans, const std::vector<std::string>& commands,
        execution::guo4::GaitProblem problem, const std::optional<std::string>& merge, const std::string& output) {
  const multibody::Robot robot = [&] {
    try {
      return io::loadModelFile(model_file);
    } catch (const common::FieldError& e) {
      throw FieldError("MODEL", e.what());
    }
  }();
  if (!execution::guo4::isHopper(robot)) throw FieldError("MODEL", "'" + robot.name + "' is not the Guo 4-link hopper");
  const execution::guo4::ExecutorSettings settings = execution::guo4::problemSettings(problem);  // no gait_library: every gait is solved
  bool all_ok = true;
  for (const std::string& file : plans) {
    const io::PlanDocument plan = io::planFromJson(io::readRequestFile(file));
    if (!plan.terrain) throw FieldError("--plan", file + ": the plan carries no terrain");
    const multibody::Robot r = io::modelForPlan(plan, std::filesystem::path(file).parent_path().string(),
                                                         model_file, "MODEL");
    const terrain::Terrain terrain(*plan.terrain);
    execution::ExecutorOptions o;
    o.guo = settings;
    slipstep::app::jobs::setForbidden(terrain, o);
    // On both plants: a step's command depends on the foothold the plant gave the step before.
    // A run that fails is the regression's business, not this tool's: its gaits are kept.
    for (const slipstep::app::jobs::Engine engine : {slipstep::app::jobs::Engine::mujoco, slipstep::app::jobs::Engine::internal}) {
      const execution::ExecutionResult e =
          execution::executePlan(r, terrain, plan.slip, plan.steps, o, slipstep::app::jobs::plantFactory(engine));
      std::cerr << "slipstep_gaits: " << file << " (" << slipstep::app::jobs::toString(engine) << "): " << toString(e.status)
                << ", " << e.steps.size() << " of " << plan.steps.size() << " steps, " << e.gaits_optimised
                << " gaits optimised\n";
    }
  }
  const multibody::Model sim = execution::guo4::executionModel(robot.model, settings);
  for (const std::string& text : commands) {
    const execution::guo4::Command c = parseCommand(text);
    if (!(c.step_length > 0.0) || !(c.speed > 0.0)) throw FieldError("--command", "step length and speed must be > 0");
    bool solved = false;
    const auto gait = execution::guo4::gaitFor(sim, c, settings, &solved);
    std::cerr << "slipstep_gaits: command " << text << ": " << (gait->ok() ? "ok" : "no feasible gait (stored as it is)")
              << (solved ? "" : " (already solved)") << "\n";
    all_ok = all_ok && gait->ok();
  }
  execution::guo4::GaitLibrary lib = execution::guo4::cachedGaits();
  for (const auto& [key, d] : lib.gaits) std::cerr << "  " << key << "\n";
  if (merge) {
    const auto old = io::loadGaitLibrary(*merge, "--merge");
    for (const auto& [key, d] : old->gaits) lib.gaits.emplace(key, d);  // this run's solves win
  }
  slipstep::app::writeTextFile(output, io::gaitLibraryToText(lib));
  std::cerr << "slipstep_gaits: " << lib.gaits.size() << " gaits written to " << output << "\n";
  return all_ok ? slipstep::app::kExitOk : slipstep::app::kExitInfeasible;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Optimise Guo 4-link gaits from scratch, as `slipstep execute` does, and write them as a "
               "slipstep.gaits/1 library (scripts/regenerate-gaits.sh).",
               "slipstep_gaits");
  std::string model_file, output;
  std::vector<std::string> plans, commands;
  execution::guo4::GaitProblem problem = execution::guo4::GaitProblem::real_sole;
  const std::map<std::string, execution::guo4::GaitProblem> problems{
      {"real_sole", execution::guo4::GaitProblem::real_sole},
      {"paper", execution::guo4::GaitProblem::paper},
      {"relaxed", execution::guo4::GaitProblem::relaxed}};
  std::optional<std::string> merge;
  app.add_option("MODEL", model_file, "the Guo 4-link model (slipstep.model/1)")->required()->check(CLI::ExistingFile);
  app.add_option("--plan", plans, "execute this plan (slipstep.plan/1, made for MODEL) and keep its gaits")
      ->check(CLI::ExistingFile);
  app.add_option("--command", commands, "solve the gait of this command LS,H,VX (m, m, m/s)");
  app.add_option("--problem", problem,
                 "the gait problem: real_sole (the executor's default), paper (Table II, F_y(T_st) = 0), relaxed "
                 "(Table II on a sole 0.1 m longer at each end)")
      ->transform(CLI::CheckedTransformer(problems, CLI::ignore_case));
  app.add_option("--merge", merge, "also keep this library's gaits (this run's solves win)")->check(CLI::ExistingFile);
  app.add_option("-o,--output", output, "the library to write")->required();
  app.footer(slipstep::app::exitCodesFooter("every command has a feasible gait (plans are executed on both plants, "
                                            "and their gaits kept, whatever their outcome)",
                                            "a command has no feasible gait (its gait is stored as it is)"));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int help = app.exit(e);  // prints the help, or the error
    return e.get_exit_code() == 0 ? help : slipstep::app::kExitUsage;
  }
  try {
    return run(model_file, plans, commands, problem, merge, output);
  } catch (const std::exception& e) {
    std::cerr << "slipstep_gaits: " << e.what() << "\n";
    return slipstep::app::kExitUsage;
  }
}
