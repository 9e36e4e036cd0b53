// The answers eodmc gives to a mistyped command line: a subcommand or an option it does not
// know is named with the nearest one it does ("did you mean build?"), by edit distance, since
// CLI11 only says that an argument was not expected.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace eodmc::cli {

// The optimal-string-alignment distance: insertions, deletions, substitutions and swaps of two
// neighbours each count 1, so that "biuld" is one step from "build".
int editDistance(const std::string& a, const std::string& b);

// The candidate nearest to `word`, when it is near enough to be a likely typo of it: within 2
// edits, or a third of the word's length for longer words.
std::optional<std::string> nearestName(const std::string& word, const std::vector<std::string>& candidates);

// "unknown subcommand 'biuld'; did you mean build?" (or the list of subcommands, when none is near).
std::string unknownSubcommandMessage(const std::string& word, const std::vector<std::string>& subcommands);

// "eodmc build: unknown option '--resolutoin'; did you mean --resolution?" (or a pointer to
// --help, when none is near or the option is one letter). `options` holds the spellings,
// dashes included.
std::string unknownOptionMessage(const std::string& command, const std::string& option,
                                 const std::vector<std::string>& options);

// The first argument that looks like an option (a dash and a letter: "-1" is a number) and is
// none of `options`, or nullopt; "--name=value" counts as "--name", "-oOUT" as "-o", and
// nothing after "--" is an option.
std::optional<std::string> firstUnknownOption(const std::vector<std::string>& args,
                                              const std::vector<std::string>& options);

}  // namespace eodmc::cli
