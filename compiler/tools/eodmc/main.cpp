// eodmc: the EODM command line. docs/cli.md describes every subcommand; each lives in its own
// <name>_command.cpp and registers itself (see command.hpp):
//
//   eodmc build IN -o OUT.eodm         compile a map (.lin, OctoMap .bt/.ot) into a .eodm map
//   eodmc info MAP.eodm                header fields and section table of a map
//   eodmc query MAP.eodm --in FILE     exact distance / sphere-collision queries, CSV out
//
// Every failure is one line on stderr ("eodmc: error: ...") and a non-zero exit status. No
// command leaves a partial output file behind: outputs go through a temporary file in the
// target's directory that is renamed into place only once it is complete (except stdout,
// devices and pipes, which are written directly).
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "temporary_file.hpp"
#include "command.hpp"
#include "command_line_mistakes.hpp"

#ifndef EODMC_VERSION
#define EODMC_VERSION "unknown"
#endif

namespace eodmc::cli {

namespace {

// A function-local static: Registration objects in other files may run before any namespace-
// scope object of this file is constructed.
std::vector<RegisteredCommand>& registry() {
  static std::vector<RegisteredCommand> commands;
  return commands;
}

}  // namespace

Registration::Registration(const char* name, const char* description, CommandFactory make) {
  registry().push_back({name, description, std::move(make)});
}

std::vector<RegisteredCommand> registeredCommands() {
  std::vector<RegisteredCommand> commands = registry();
  std::sort(commands.begin(), commands.end(),
            [](const RegisteredCommand& a, const RegisteredCommand& b) { return a.name < b.name; });
  return commands;
}

}  // namespace eodmc::cli

namespace {

using eodmc::cli::RegisteredCommand;

// What a bare `eodmc` prints: the registered subcommands, the same table --help lists.
void printSubcommands(const std::vector<RegisteredCommand>& commands) {
  std::printf("usage: eodmc SUBCOMMAND [ARGS]   (eodmc SUBCOMMAND --help for its options; docs/cli.md)\n\nsubcommands:\n");
  for (const RegisteredCommand& c : commands) std::printf("  %-9s %s\n", c.name.c_str(), c.description.c_str());
}

// Every spelling of `app`'s options, dashes included (those of its option groups too).
std::vector<std::string> optionSpellings(const CLI::App& app) {
  std::vector<std::string> spellings;
  for (const CLI::Option* o : app.get_options()) {
    for (const std::string& l : o->get_lnames()) spellings.push_back("--" + l);
    for (const std::string& s : o->get_snames()) spellings.push_back("-" + s);
  }
  const auto isGroup = [](const CLI::App* sub) { return sub->get_name().empty(); };  // CLI11's option groups
  for (const CLI::App* group : app.get_subcommands(isGroup)) {
    const std::vector<std::string> more = optionSpellings(*group);
    spellings.insert(spellings.end(), more.begin(), more.end());
  }
  return spellings;
}

// A clearer answer than CLI11's to a mistyped subcommand or option, or "" when the mistake is
// neither (a missing value, a required option left out: CLI11's own message says it well).
std::string mistakeMessage(const CLI::App& app, const std::vector<std::string>& args,
                           const std::vector<RegisteredCommand>& commands) {
  std::vector<std::string> names;
  for (const RegisteredCommand& c : commands) names.push_back(c.name);
  const auto word = std::find_if(args.begin(), args.end(), [](const std::string& a) { return a.empty() || a[0] != '-'; });
  const std::vector<std::string> before(args.begin(), word);
  if (const std::optional<std::string> unknown = eodmc::cli::firstUnknownOption(before, optionSpellings(app)))
    return eodmc::cli::unknownOptionMessage("eodmc", *unknown, optionSpellings(app));
  if (word == args.end()) return "";
  if (std::find(names.begin(), names.end(), *word) == names.end())
    return eodmc::cli::unknownSubcommandMessage(*word, names);
  const CLI::App* sub = app.get_subcommand(*word);
  std::string command = "eodmc " + *word;
  auto rest = word + 1;
  // A subcommand of subcommands (eodmc atlas build): the first word after it names one.
  const auto named = [](const CLI::App* s) { return !s->get_name().empty(); };
  while (!sub->get_subcommands(named).empty()) {
    const auto next = std::find_if(rest, args.end(), [](const std::string& a) { return a.empty() || a[0] != '-'; });
    if (const std::optional<std::string> unknown =
            eodmc::cli::firstUnknownOption(std::vector<std::string>(rest, next), optionSpellings(*sub)))
      return eodmc::cli::unknownOptionMessage(command, *unknown, optionSpellings(*sub));
    if (next == args.end()) return "";
    std::vector<std::string> inner;
    for (const CLI::App* s : sub->get_subcommands(named)) inner.push_back(s->get_name());
    if (std::find(inner.begin(), inner.end(), *next) == inner.end())
      return command + ": " + eodmc::cli::unknownSubcommandMessage(*next, inner);
    sub = sub->get_subcommand(*next);
    command += " " + *next;
    rest = next + 1;
  }
  const std::vector<std::string> after(rest, args.end());
  if (const std::optional<std::string> unknown = eodmc::cli::firstUnknownOption(after, optionSpellings(*sub)))
    return eodmc::cli::unknownOptionMessage(command, *unknown, optionSpellings(*sub));
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eodmc " EODMC_VERSION ": compile octree maps into exact distance maps (.eodm) and query them",
               "eodmc"};
  app.set_version_flag("--version", EODMC_VERSION);
  app.require_subcommand(1);

  struct Added {
    std::unique_ptr<eodmc::cli::Command> command;
    CLI::App* app;
  };
  std::vector<Added> commands;
  const std::vector<RegisteredCommand> registered = eodmc::cli::registeredCommands();
  for (const RegisteredCommand& r : registered) {
    std::unique_ptr<eodmc::cli::Command> command = r.make();
    CLI::App* sub = app.add_subcommand(r.name, r.description);
    command->addOptions(*sub);
    commands.push_back({std::move(command), sub});
  }
  if (argc == 1) {  // nothing was done: a script that forgot the subcommand fails
    printSubcommands(registered);
    return 1;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const std::string mistake =
        e.get_exit_code() == 0 ? "" : mistakeMessage(app, std::vector<std::string>(argv + 1, argv + argc), registered);
    if (mistake.empty()) return app.exit(e);
    std::fprintf(stderr, "eodmc: error: %s\n", mistake.c_str());
    return e.get_exit_code();
  }
  eodmc::installTemporaryCleanup();  // TERM, INT, HUP during a write leave no temporary

  try {
    for (const Added& c : commands) {
      if (!c.app->parsed()) continue;
      c.command->checkFiles();
      const int status = c.command->run();
      // A report that could not be written (a full disk, a closed pipe) is a failure too.
      if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
        std::fprintf(stderr, "eodmc: error: writing the report to standard output: %s\n", std::strerror(errno));
        return 1;
      }
      return status;
    }
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "eodmc: error: %s\n", e.what());
    return 1;
  }
  return 1;
}
