// The build options, declared once: the name, type, default, the sources each applies to and the
// help text. `eodmc build` registers its flags from this table and eodm.build its keyword
// arguments (the name with '_' for '-'); both hand the values to the table's setters, and the
// front door (eodmc.hpp) refuses, through the table, an option set for a source it does not
// apply to.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "eodmc/compile_options.hpp"
#include "map_input.hpp"

namespace eodmc {

// The kinds of source an option applies to (SourceKind, map_input.hpp).
using SourceKinds = unsigned;  // bit (1 << kind) for each kind
constexpr SourceKinds kindBit(SourceKind k) { return 1u << static_cast<unsigned>(k); }
inline constexpr SourceKinds kEverySource = ~0u;

enum class OptionType {
  Flag,      // bool
  Count,     // an unsigned integer in [min, max]
  Number,    // a double in [min, max]
  Choice,    // one of `choices`
  Numbers,   // min to max doubles (--origin, --bbox)
  ByteSize,  // bytes, or text with K/M/G/T (memory_budget.hpp's parseByteSize)
};

// A value as a caller gives it: Flag bool, Count uint64_t, Number double, Choice std::string,
// Numbers the doubles, ByteSize either a count or its text.
using OptionValue = std::variant<bool, uint64_t, double, std::string, std::vector<double>>;

struct OptionSpec {
  const char* name;          // "max-list-length": eodmc build --max-list-length, eodm.build(max_list_length=)
  OptionType type;
  const char* valueName;     // for --help: "N", "P", "X,Y[,Z]"
  const char* defaultText;   // for --help; "" when the default depends on the source
  SourceKinds appliesTo;
  const char* help;
  std::array<const char*, 2> choices;  // Choice
  double min, max;                     // Count and Number: the range; Numbers: how many
  char delimiter;                      // Numbers on the command line: ',' for X,Y,Z; 0 for separate words
  // Checks the value (type, range, choice, count) and sets it; throws OptionError.
  void (*set)(CompileOptions& options, const OptionValue& value);
  // Whether the options set it (nullptr for options that apply to every source).
  bool (*isSet)(const CompileOptions& options);
};

const std::vector<OptionSpec>& optionTable();

// By its name, with '-' or '_' between words; nullptr for none.
const OptionSpec* findOption(const std::string& name);

// The kind of a source file of that format (its row of inputKinds()).
SourceKind sourceKindOf(InputFormat format);

// What a message calls a source of this kind: ".lin", "OctoMap", ..., "node list".
const char* sourceKindName(SourceKind kind);

// Throws OptionError for the first option set that does not apply to `kind` ("--bbox does not
// apply to .lin input map.lin"; `source` names it), and for a --margin given with --bbox.
void checkOptionsApply(const CompileOptions& options, SourceKind kind, const std::string& source);

// What a point cloud's reading needs of its options together (checkOptionsApply calls it): a
// --resolution, and --free-space rays with --unknown occupied or neither (docs/cli.md, "Point
// cloud input"); OptionError naming `source` otherwise.
void checkPointCloudOptions(const CompileOptions& options, const std::string& source);

}  // namespace eodmc
