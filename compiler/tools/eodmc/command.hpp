// What the eodmc subcommands share: the Command interface they implement, the registry main()
// builds the command line from, and a stopwatch for the summaries.
//
// A subcommand is one file, <name>_command.cpp, that defines a Command and registers it with
// one line at namespace scope:
//
//   const eodmc::cli::Registration kVerify{"verify", "Check a .eodm map in full",
//                                          [] { return std::make_unique<VerifyCommand>(); }};
//
// plus the file's entry in compiler/CMakeLists.txt. The files are compiled into the eodmc
// executable itself (not a static library, whose linker could drop an object nothing refers
// to, registration and all).
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace eodmc::cli {

class Command {
 public:
  virtual ~Command() = default;
  // Adds the subcommand's arguments and options to `cmd`, bound to this object's members.
  virtual void addOptions(CLI::App& cmd) = 0;
  // Runs once the command line has been parsed into the members; returns the exit status and
  // throws std::exception on failure (main prints "eodmc: error: what()").
  virtual int run() = 0;
};

using CommandFactory = std::function<std::unique_ptr<Command>()>;

// Registers a subcommand during static initialisation.
class Registration {
 public:
  Registration(const char* name, const char* description, CommandFactory make);
};

struct RegisteredCommand {
  std::string name;
  std::string description;  // one line, for --help
  CommandFactory make;
};

// Every registered subcommand, sorted by name: --help lists them in an order that does not
// depend on link order.
std::vector<RegisteredCommand> registeredCommands();

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace eodmc::cli
