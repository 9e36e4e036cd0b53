// The checks every command makes of its input files before it runs (command.hpp, FileKind).
#include <sys/stat.h>

#include <optional>
#include <string>

#include "command.hpp"
#include "eodm/atlas_format.hpp"
#include "input_checks.hpp"
#include "map_input.hpp"
#include "eodmc/input_error.hpp"

namespace eodmc::cli {

namespace {

// "maps/scan.bt" -> "scan.eodm": the output a first build would write.
std::string compiledNameFor(const std::string& source) {
  const size_t slash = source.find_last_of('/');
  std::string name = slash == std::string::npos ? source : source.substr(slash + 1);
  const size_t dot = name.find_last_of('.');
  return (dot == std::string::npos ? name : name.substr(0, dot)) + ".eodm";
}

void refuseSourceMap(const std::string& path) {
  const std::optional<InputFormat> format = sourceFormatOf(path);
  if (!format) return;
  throw InputError(path + ": a source map (" + inputFormatName(*format) + "), not a compiled .eodm map: run `eodmc build " +
                   path + " -o " + compiledNameFor(path) + "` first");
}

void refuseCompiledMap(const std::string& path) {
  if (isCompiledMapName(path))
    throw InputError(path + ": already a compiled map, which eodmc info describes; eodmc build reads source maps: " +
                     sourceMapExtensions());
}

}  // namespace

bool isAtlasDirectory(const std::string& path) {
  struct stat st {};
  const std::string manifest = path + "/" + eodm::format::kManifestName;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode) && ::stat(manifest.c_str(), &st) == 0;
}

void Command::checkInputFiles() const {
  for (const InputFile& f : inputFiles_) {
    for (const std::string& path : f.path ? std::vector<std::string>{*f.path} : *f.paths) {
      if (path.empty() || path == "-") continue;
      if (f.kind == FileKind::MapOrAtlas && isAtlasDirectory(path)) continue;
      refuseDirectory(path);
      if (f.kind == FileKind::CompiledMap || f.kind == FileKind::MapOrAtlas) refuseSourceMap(path);
      if (f.kind == FileKind::SourceMap) refuseCompiledMap(path);
    }
  }
}

CLI::Option* Command::addInputFile(CLI::App& cmd, const std::string& name, std::string& path, const std::string& help,
                                   FileKind kind) {
  inputFiles_.push_back({&path, nullptr, kind});
  return cmd.add_option(name, path, help);
}

CLI::Option* Command::addInputFiles(CLI::App& cmd, const std::string& name, std::vector<std::string>& paths,
                                    const std::string& help, FileKind kind) {
  inputFiles_.push_back({nullptr, &paths, kind});
  return cmd.add_option(name, paths, help);
}

}  // namespace eodmc::cli
