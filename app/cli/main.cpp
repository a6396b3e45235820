// slipstep: the command-line front end. The only place (with the service) that knows argv,
// stdin/stdout and exit codes; everything it does goes through the libraries.
#include <algorithm>
#include <exception>
#include <iostream>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include <slipstep/io/json_codec.hpp>

#include <slipstep/common/strict_fields.hpp>
#include <slipstep/terrain/terrain.hpp>

namespace {

using slipstep::app::Command;
using slipstep::app::kExitOk;
using slipstep::app::kExitUsage;
using Commands = std::vector<std::unique_ptr<Command>>;

bool isOption(std::string_view word) { return word.size() > 1 && word.front() == '-'; }

std::string join(const std::vector<std::string_view>& v) {
  std::string s;
  for (std::string_view x : v) s += (s.empty() ? "" : ", ") + std::string(x);
  return s;
}

// The named subcommands of `app` (CLI11 makes option groups nameless subcommands).
std::vector<CLI::App*> namedSubcommands(CLI::App& app) {
  return app.get_subcommands([](CLI::App* s) { return !s->get_name().empty(); });
}
std::vector<std::string_view> subcommandNames(CLI::App& app) {
  std::vector<std::string_view> names;
  for (const CLI::App* s : namedSubcommands(app)) names.push_back(s->get_name());
  return names;
}
CLI::App* findSubcommand(CLI::App& app, std::string_view name) {
  for (CLI::App* s : namedSubcommands(app))
    if (s->get_name() == name) return s;
  return nullptr;
}

// "slipstep terrain generate": the words that reach `app`.
std::string pathOf(const CLI::App& app) {
  std::string p = app.get_name();
  for (const CLI::App* a = app.get_parent(); a != nullptr; a = a->get_parent()) p = a->get_name() + " " + p;
  return p;
}

// The command that `app` belongs to; nullptr for the top level.
const Command* ownerOf(const CLI::App& app, const Commands& commands) {
  const CLI::App* top = &app;
  while (top->get_parent() != nullptr && top->get_parent()->get_parent() != nullptr) top = top->get_parent();
  for (const auto& c : commands)
    if (c->app() == top) return c.get();
  return nullptr;
}

// A usage error: one line naming the subcommand and the problem, one saying where to read
// more. Never the whole help: it buries the one line that matters.
int usage(const CLI::App& where, const std::string& message, bool about_subcommands) {
  const std::string path = pathOf(where);
  std::cerr << path << ": " << message << "\n"
            << "run '" << path << " --help' for " << (about_subcommands ? "the list" : "usage") << "\n";
  return kExitUsage;
}

// `word` where `where` expects a subcommand (empty: none was given).
int unplacedSubcommand(CLI::App& where, std::string_view word, const Commands& commands) {
  if (const Command* c = ownerOf(where, commands))
    if (std::string m = c->explainUnplaced(where, word); !m.empty()) return usage(where, m, true);
  const std::vector<std::string_view> names = subcommandNames(where);
  if (names.empty()) return usage(where, "unexpected argument '" + std::string(word) + "'", false);
  if (word.empty()) return usage(where, "a subcommand is required: one of " + join(names), true);
  const std::string near = slipstep::common::nearestName(word, names);
  const std::string w(word);
  return usage(where,
               near.empty() ? "unknown subcommand '" + w + "'; subcommands: " + join(names)
                            : "unknown subcommand '" + w + "'; did you mean '" + near + "'?",
               true);
}

// An option `word` that `where` does not take.
int unknownOption(CLI::App& where, std::string_view word, const Commands& commands) {
  if (const Command* c = ownerOf(where, commands))
    if (std::string m = c->explainUnplaced(where, word); !m.empty()) return usage(where, m, false);
  const std::string name(word.substr(0, word.find('=')));
  std::vector<std::string> flags;  // owns the names the candidates view
  std::vector<CLI::App*> apps{&where};
  for (CLI::App* g : where.get_subcommands([](CLI::App* s) { return s->get_name().empty(); })) apps.push_back(g);
  for (const CLI::App* a : apps)
    for (const CLI::Option* o : a->get_options()) {
      for (const std::string& l : o->get_lnames()) flags.push_back("--" + l);
      for (const std::string& s : o->get_snames()) flags.push_back("-" + s);
    }
  const std::vector<std::string_view> candidates(flags.begin(), flags.end());
  // A short option is one letter away from every other: no suggestion for those.
  const std::string near = name.size() > 2 ? slipstep::common::nearestName(name, candidates) : "";
  return usage(where, "unknown option '" + name + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?"), false);
}

// `slipstep help [CMD [SUB]]`: the help of that (sub)command, as `slipstep CMD SUB --help`.
int help(CLI::App& app, std::span<const std::string> words, const Commands& commands) {
  CLI::App* at = &app;
  for (const std::string& w : words) {
    if (isOption(w)) continue;  // `slipstep help plan --compact`: the help of plan
    CLI::App* next = findSubcommand(*at, w);
    if (next == nullptr) return unplacedSubcommand(*at, w, commands);
    at = next;
  }
  std::cout << at->help(at->get_parent() != nullptr ? pathOf(*at->get_parent()) : "");
  return kExitOk;
}

// The apps argv selected, from the top: slipstep, terrain, generate, stairs.
std::vector<CLI::App*> parsedChain(CLI::App& app) {
  std::vector<CLI::App*> chain{&app};
  for (;;) {
    CLI::App* next = nullptr;
    for (CLI::App* s : chain.back()->get_subcommands())
      if (!s->get_name().empty()) next = s;
    if (next == nullptr) return chain;
    chain.push_back(next);
  }
}

// What CLI11 calls a type ("FLOAT", "UINT", "INT", "TEXT"), for a person.
std::string typeForPeople(const CLI::Option* o) {
  const std::string type = o != nullptr ? o->get_type_name() : "";
  if (type.rfind("FLOAT", 0) == 0) return "a number";
  if (type.rfind("UINT", 0) == 0) return "a non-negative integer";
  if (type.rfind("INT", 0) == 0) return "an integer";
  return "a value";
}

// A CLI11 parse error in our words: one line, the flag and the rule, no CLI11 jargon.
int reportParseError(CLI::App& app, const CLI::ParseError& e, const Commands& commands) {
  const std::vector<CLI::App*> chain = parsedChain(app);
  CLI::App& deepest = *chain.back();
  if (dynamic_cast<const slipstep::app::UsageError*>(&e) != nullptr) return usage(deepest, e.what(), false);

  // An unknown option first, whatever CLI11 threw: in `jump --alpah-to 1` the stray value
  // becomes the REQUEST positional, and "REQUEST: File does not exist: 1" hides the typo.
  for (CLI::App* a : chain)
    for (const std::string& w : a->remaining())
      if (isOption(w)) return unknownOption(*a, w, commands);

  // Words CLI11 could not place: a missing or unknown subcommand, an unknown option, a stray
  // argument. They sit in the first app down the chain that kept them.
  const bool missing_subcommand = dynamic_cast<const CLI::RequiredError*>(&e) != nullptr &&
                                  deepest.get_require_subcommand_min() > 0 && !namedSubcommands(deepest).empty();
  if (missing_subcommand || dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    CLI::App* where = &deepest;
    for (CLI::App* a : chain)
      if (a->remaining_size() > 0) {
        where = a;
        break;
      }
    const std::vector<std::string> words = where->remaining();
    if (words.empty()) return unplacedSubcommand(*where, "", commands);
    if (isOption(words.front())) return unknownOption(*where, words.front(), commands);
    return unplacedSubcommand(*where, words.front(), commands);
  }

  std::string message = e.what();
  // "Could not convert: --y = abc"
  constexpr std::string_view kConvert = "Could not convert: ";
  if (dynamic_cast<const CLI::ConversionError*>(&e) != nullptr && message.rfind(kConvert, 0) == 0) {
    const std::size_t eq = message.find(" = ");
    if (eq != std::string::npos) {
      const std::string name = message.substr(kConvert.size(), eq - kConvert.size());
      const std::string value = message.substr(eq + 3);
      const CLI::Option* o = deepest.get_option_no_throw(name);
      message = name + ": expected " + typeForPeople(o) + ", got '" + value + "'";
    }
  }
  // "--y: 1 required FLOAT missing": the flag came last, without its value.
  constexpr std::string_view kMissing = " missing";
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr && message.find(" required ") != std::string::npos &&
      message.size() > kMissing.size() &&
      message.compare(message.size() - kMissing.size(), kMissing.size(), kMissing) == 0) {
    const std::string name = message.substr(0, message.find(": "));
    message = name + ": needs " + typeForPeople(deepest.get_option_no_throw(name)) + " after it";
  }
  // "--vx: At Most 1 required but received 2": the flag was given twice.
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr && message.find("At Most 1 required") != std::string::npos)
    message = message.substr(0, message.find(": ")) + ": given more than once (give it once)";
  // CLI::ExistingFile's "REQUEST: File does not exist: x.json".
  constexpr std::string_view kNoFile = "File does not exist: ";
  if (const std::size_t at = message.find(kNoFile); at != std::string::npos)
    message.replace(at, kNoFile.size(), "no such file: ");
  // "MODEL is required": say what the missing argument is.
  constexpr std::string_view kRequired = " is required";
  if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && message.size() > kRequired.size() &&
      message.compare(message.size() - kRequired.size(), kRequired.size(), kRequired) == 0) {
    const std::string name = message.substr(0, message.size() - kRequired.size());
    if (const CLI::Option* o = deepest.get_option_no_throw(name); o != nullptr && o->get_positional())
      message = "missing " + name + ": " + o->get_description();
  }
  return usage(deepest, message, false);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace slipstep::app;
  CLI::App app{"slipstep " SLIPSTEP_VERSION
               ": footstep and foothold planning for hopping and running robots on the "
               "active SLIP (Piovan and Byl). SI units, radians.",
               "slipstep"};
  app.set_version_flag("--version", "slipstep " SLIPSTEP_VERSION);
  app.require_subcommand(1);
  app.footer("Run 'slipstep help CMD' (or 'slipstep CMD --help') for the options of CMD.\n\n" +
             exitCodesFooter("success", "a well-formed request with no feasible answer (what was found is still "
                                        "written; see each subcommand)"));
  Commands commands;
  commands.push_back(makeJumpCommand(app));
  commands.push_back(makeTerrainCommand(app));
  commands.push_back(makeSegmentCommand(app));
  commands.push_back(makePlanCommand(app));
  commands.push_back(makeServeCommand(app));
  commands.push_back(makeExperimentCommand(app));
  commands.push_back(makeModelCommand(app));
  commands.push_back(makeExecuteCommand(app));
  commands.push_back(makeWalkCommand(app));
  commands.push_back(makeCampaignCommand(app));
  commands.push_back(makeEnvelopeCommand(app));
  commands.push_back(makeViewCommand(app));

  // The first word is the subcommand (the top level's options are flags, so it is the first
  // word not starting with '-'). Checked here because CLI11 would take an unknown one for a
  // stray argument and say "A subcommand is required", or print the top-level help for
  // `slipstep plna --help`.
  const std::vector<std::string> args(argv + std::min(argc, 1), argv + argc);
  const auto first = std::find_if(args.begin(), args.end(), [](const std::string& a) { return !isOption(a); });
  if (first != args.end()) {
    if (*first == "help") return help(app, std::span(first + 1, args.end()), commands);
    if (findSubcommand(app, *first) == nullptr) return unplacedSubcommand(app, *first, commands);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    return reportParseError(app, e, commands);
  }
  try {
    for (auto& c : commands)
      if (c->app()->parsed()) return c->run();
  } catch (const slipstep::common::FieldError& e) {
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
    return kExitInternal;
  }
  return kExitUsage;
}
