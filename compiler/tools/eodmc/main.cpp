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
#include <utility>

#include "eodmc/temporary_file.hpp"
#include "command.hpp"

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
  for (const eodmc::cli::RegisteredCommand& r : eodmc::cli::registeredCommands()) {
    std::unique_ptr<eodmc::cli::Command> command = r.make();
    CLI::App* sub = app.add_subcommand(r.name, r.description);
    command->addOptions(*sub);
    commands.push_back({std::move(command), sub});
  }
  CLI11_PARSE(app, argc, argv);
  eodmc::installTemporaryCleanup();  // TERM, INT, HUP during a write leave no temporary

  try {
    for (const Added& c : commands) {
      if (!c.app->parsed()) continue;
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
