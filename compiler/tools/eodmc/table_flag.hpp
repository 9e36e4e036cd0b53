// The option table's options (option_table.hpp) as command-line flags: what eodmc build
// registers for every option, and eodmc atlas build for those that say how its source is read,
// so that both read a source with the same flags, parsed and checked by the table's setters.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "eodmc/compile_options.hpp"
#include "option_table.hpp"

namespace eodmc::cli {

// One table option on the command line: CLI11 parses into the member its type uses.
struct TableFlag {
  const OptionSpec* spec = nullptr;
  CLI::Option* option = nullptr;
  bool flag = false;
  uint64_t count = 0;
  double number = 0;
  std::string text;
  std::vector<double> numbers;

  void add(CLI::App& cmd, const OptionSpec& s) {
    spec = &s;
    const std::string name = std::string("--") + s.name;
    switch (s.type) {
      case OptionType::Flag: option = cmd.add_flag(name, flag, s.help); return;
      case OptionType::Count: option = cmd.add_option(name, count, s.help); break;
      case OptionType::Number: option = cmd.add_option(name, number, s.help); break;
      case OptionType::Choice:
      case OptionType::ByteSize: option = cmd.add_option(name, text, s.help); break;
      case OptionType::Numbers:
        option = cmd.add_option(name, numbers, s.help)->expected(static_cast<int>(s.min), static_cast<int>(s.max));
        if (s.delimiter) option->delimiter(s.delimiter);
        else option->allow_extra_args(false);
        break;
    }
    option->type_name(s.valueName);
    if (*s.defaultText) option->default_str(s.defaultText);
  }

  OptionValue value() const {
    switch (spec->type) {
      case OptionType::Flag: return flag;
      case OptionType::Count: return count;
      case OptionType::Number: return number;
      case OptionType::Choice:
      case OptionType::ByteSize: return text;
      case OptionType::Numbers: return numbers;
    }
    return flag;
  }

  // The value given on the command line, if any, set into `options` by the table's setter.
  void apply(CompileOptions& options) const {
    if (option->count() > 0) spec->set(options, value());
  }
};

}  // namespace eodmc::cli
