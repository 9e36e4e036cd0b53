#include "command_line_mistakes.hpp"

#include <algorithm>
#include <cctype>

namespace eodmc::cli {

int editDistance(const std::string& a, const std::string& b) {
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::optional<std::string> nearestName(const std::string& word, const std::vector<std::string>& candidates) {
  const int allowed = std::max(2, static_cast<int>(word.size()) / 3);
  std::optional<std::string> best;
  int bestDistance = allowed + 1;
  for (const std::string& c : candidates) {
    const int distance = editDistance(word, c);
    if (distance < bestDistance) best = c, bestDistance = distance;
  }
  return best;
}

std::string unknownSubcommandMessage(const std::string& word, const std::vector<std::string>& subcommands) {
  std::string message = "unknown subcommand '" + word + "'";
  if (const std::optional<std::string> near = nearestName(word, subcommands)) return message + "; did you mean " + *near + "?";
  message += "; the subcommands are";
  for (size_t i = 0; i < subcommands.size(); ++i) message += (i ? ", " : " ") + subcommands[i];
  return message;
}

std::string unknownOptionMessage(const std::string& command, const std::string& option,
                                 const std::vector<std::string>& options) {
  std::string message = command + ": unknown option '" + option + "'";
  // A one-letter option is one edit from every other: no guess is better than a wrong one.
  const bool oneLetter = option.size() == 2;
  if (const std::optional<std::string> near = nearestName(option, options); near && !oneLetter)
    return message + "; did you mean " + *near + "?";
  return message + " (" + command + " --help lists the options)";
}

namespace {

bool looksLikeOption(const std::string& arg) {
  const size_t dashes = arg.rfind("--", 0) == 0 ? 2 : arg.rfind('-', 0) == 0 ? 1 : 0;
  return dashes > 0 && arg.size() > dashes && std::isalpha(static_cast<unsigned char>(arg[dashes]));
}

}  // namespace

std::optional<std::string> firstUnknownOption(const std::vector<std::string>& args,
                                              const std::vector<std::string>& options) {
  for (const std::string& arg : args) {
    if (arg == "--") break;
    if (!looksLikeOption(arg)) continue;
    // "-oOUT" is -o with its value attached; "--name=value" is --name.
    const std::string name = arg[1] == '-' ? arg.substr(0, arg.find('=')) : arg.substr(0, 2);
    if (std::find(options.begin(), options.end(), name) == options.end()) return name;
  }
  return std::nullopt;
}

}  // namespace eodmc::cli
