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

// What an input file argument must be. Every command checks its inputs the same way before it
// runs (Command::checkFiles), so that one mistake gets one answer whichever command it is made
// with.
enum class FileKind {
  CompiledMap,  // a .eodm map or a packed one: a source map's extension says to build it first
  MapOrAtlas,   // the same, or an atlas directory (one holding manifest.eodm-atlas, docs/atlas.md)
  SourceMap,    // what eodmc build reads: a .eodm or .eodm.zst is already compiled
  File,         // any other file read (spheres, a URDF)
  Directory,    // an atlas or a plan directory, which the command's own reader checks
};

// A directory holding an atlas manifest: what eodmc query and info take for an atlas.
bool isAtlasDirectory(const std::string& path);

class Command {
 public:
  virtual ~Command() = default;
  // Adds the subcommand's arguments and options to `cmd`, bound to this object's members.
  virtual void addOptions(CLI::App& cmd) = 0;
  // Runs once the command line has been parsed into the members; returns the exit status and
  // throws std::exception on failure (main prints "eodmc: error: what()").
  virtual int run() = 0;

  // Throws InputError for an input file given as a directory, or of the wrong FileKind; "-"
  // (stdin) and options left out pass. Then the one rule for outputs over inputs: throws
  // std::runtime_error when an output that exists is one of the inputs (the same device and
  // inode, by any name or link; an atlas directory's inputs are its manifest, tiles and
  // generations too), which writing it would destroy (refuseOutputOverInputs). main() calls it
  // before run().
  void checkFiles() const;

 protected:
  // Adds an option (or, for a name without dashes, a positional argument) naming an input file
  // of `kind`, checked by checkInputFiles.
  CLI::Option* addInputFile(CLI::App& cmd, const std::string& name, std::string& path, const std::string& help,
                            FileKind kind);
  // The same for a positional argument that takes one or more files.
  CLI::Option* addInputFiles(CLI::App& cmd, const std::string& name, std::vector<std::string>& paths,
                             const std::string& help, FileKind kind);
  // An option (or positional argument) naming a file or directory the command writes: checked by
  // checkFiles against every input of the command.
  CLI::Option* addOutputFile(CLI::App& cmd, const std::string& name, std::string& path, const std::string& help);

 private:
  struct InputFile {
    const std::string* path;  // one file, or
    const std::vector<std::string>* paths;  // several
    FileKind kind;
  };
  std::vector<InputFile> inputFiles_;
  std::vector<const std::string*> outputFiles_;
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
