// The checks every command makes of its input and output files before it runs (command.hpp,
// FileKind, Command::checkFiles).
#include <sys/stat.h>

#include <optional>
#include <string>

#include "atlas_directory.hpp"
#include "command.hpp"
#include "eodm/atlas_format.hpp"
#include "input_checks.hpp"
#include "map_input.hpp"
#include "eodmc/input_error.hpp"
#include "temporary_file.hpp"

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

// The files `path` stands for as an input: itself and, for an atlas directory, the files a reader
// of it reads (its manifest, its tiles, its kept generations), which no output may replace.
void addReadFiles(const std::string& path, std::vector<std::string>& files) {
  files.push_back(path);
  if (!isAtlasDirectory(path)) return;
  files.push_back(path + "/" + eodm::format::kManifestName);
  for (const char* sub : {eodm::format::kTilesDirectory, eodm::format::kGenerationsDirectory})
    for (const std::string& name : directoryEntries(path + "/" + sub)) files.push_back(path + "/" + sub + "/" + name);
}

}  // namespace

bool isAtlasDirectory(const std::string& path) {
  struct stat st {};
  const std::string manifest = path + "/" + eodm::format::kManifestName;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode) && ::stat(manifest.c_str(), &st) == 0;
}

void Command::checkFiles() const {
  std::vector<std::string> inputs;
  for (const InputFile& f : inputFiles_) {
    for (const std::string& path : f.path ? std::vector<std::string>{*f.path} : *f.paths) {
      if (path.empty() || path == "-") continue;
      inputs.push_back(path);
      if (f.kind == FileKind::Directory || (f.kind == FileKind::MapOrAtlas && isAtlasDirectory(path))) continue;
      refuseDirectory(path);
      if (f.kind == FileKind::CompiledMap || f.kind == FileKind::MapOrAtlas) refuseSourceMap(path);
      if (f.kind == FileKind::SourceMap) refuseCompiledMap(path);
    }
  }
  // An atlas's files are listed only when an output already exists: a new one replaces nothing.
  std::vector<std::string> read;
  bool listed = false;
  for (const std::string* output : outputFiles_) {
    struct stat st {};
    if (output->empty() || *output == "-" || ::stat(output->c_str(), &st) != 0) continue;
    if (!listed)
      for (const std::string& path : inputs) addReadFiles(path, read);
    listed = true;
    refuseOutputOverInputs(read, *output);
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

CLI::Option* Command::addOutputFile(CLI::App& cmd, const std::string& name, std::string& path, const std::string& help) {
  outputFiles_.push_back(&path);
  return cmd.add_option(name, path, help);
}

}  // namespace eodmc::cli
