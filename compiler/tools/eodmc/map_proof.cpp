// MapProof (map_proof.hpp): verify's proof, with the options and the wording every command that
// runs it shares.
#include "map_proof.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "progress_line.hpp"

namespace eodmc::cli {

namespace {

// The two answers of the `checked` line, the same words as verify's report ("indices ok",
// "geometry ok", "rebuild ok").
constexpr const char* kChecked = "checked     ";
constexpr const char* kWithoutRebuild =
    "header, checksums, indices and geometry (Verify::Full, as eodmc verify --quick); rebuild not run: --full runs it, as "
    "eodmc verify does";

// Without --max-memory (defaultRebuildMemory, map_rebuild.hpp).
const std::string kDefaultCap = "the larger of 256 MiB and 96 bytes per byte of the map (240 per byte of a packed file, "
                                "which is unpacked only within that cap), at most half the physical memory";

}  // namespace

void MapProof::addToVerify(CLI::App& cmd) {
  verify_ = true;
  cmd.add_flag("--quick", quick_,
               "skip the rebuild: checksums, indices, black set and bounds only (a fraction of the time)");
  cmd.add_option("--threads", threads_, "worker threads for the rebuild, 0: one per core")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  maxMemory_.add(cmd, "a hard cap on the memory the rebuild uses, checked against its estimate and its measured use as in "
                      "eodmc build", kDefaultCap);
}

void MapProof::addToCommand(CLI::App& cmd, const std::string& command) {
  command_ = command;
  task_ = command + " --full's rebuild";
  CLI::Option* full = cmd.add_flag(
      "--full", full_,
      "also rebuild the map from its own boxes and compare it byte for byte, the proof eodmc verify runs (about as long "
      "as a build's encoding)");
  cmd.add_option("--threads", threads_, "with --full: worker threads for the rebuild, 0: one per core")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str()
      ->needs(full);
  maxMemory_.add(cmd, "with --full: a hard cap on the memory the rebuild uses, as in eodmc verify", kDefaultCap)->needs(full);
  cmd.footer("Checks the map as Verify::Full does (header, checksums, indices and geometry: what eodmc verify --quick "
             "checks) and says so in its `checked` line; --full adds the rebuild, the whole proof of eodmc verify "
             "(docs/cli.md, \"What each command checks\").");
}

AlignedBytes MapProof::read(const std::string& path) {
  const AlignedBytes head = readWholeFile(path, 4);
  packed_ = isZstdFrame(head.data(), head.size());
  fileBytes_ = std::filesystem::file_size(path);  // a regular file: readWholeFile refuses anything else
  if (!packed_ || maxMemory_.given()) return readMapFile(path);
  return readMapFile(path, defaultRebuildMemory(fileBytes_, true), defaultRebuildMemoryText(fileBytes_, true) +
                                                                       "; raise --max-memory");
}

uint64_t MapProof::maxMemory(uint64_t mapBytes) const {
  if (maxMemory_.given()) return maxMemory_.bytes();
  return fileBytes_ ? defaultRebuildMemory(fileBytes_, packed_) : defaultRebuildMemory(mapBytes);
}

MemoryWatch::Wording MapProof::wording(uint64_t mapBytes, const std::string& stdoutPrefix) const {
  return MemoryWatch::Wording{task_, "raise --max-memory", stdoutPrefix,
                              maxMemory_.given() ? ""
                              : fileBytes_       ? defaultRebuildMemoryText(fileBytes_, packed_)
                                                 : defaultRebuildMemoryText(mapBytes)};
}

RebuildComparison MapProof::rebuild(const unsigned char* data, size_t size, const std::string& name) const {
  ProgressLine progress(command_.c_str(), true);
  RebuildOptions options;
  options.threads = threads_;
  options.maxMemory = maxMemory(size);
  if (!maxMemory_.given())
    options.maxMemoryText = fileBytes_ ? defaultRebuildMemoryText(fileBytes_, packed_) : defaultRebuildMemoryText(size);
  options.task = task_;
  options.progress = [&progress](const char* stage, double fraction) { progress.report(stage, fraction); };
  return rebuildAndCompare(data, size, name, options);  // ~ProgressLine clears the line, on a throw too
}

MapProof::Proven MapProof::prove(const unsigned char* data, size_t size, const std::string& name) const {
  Proven p{eodm::Map::view(data, size, eodm::OpenOptions{eodm::Verify::Full, name.c_str()}), ""};  // throws if damaged
  if (!rebuilds()) {
    p.checked = std::string(kChecked) + kWithoutRebuild;
    return p;
  }
  const MemoryWatch watch(maxMemory(size), name, wording(size, ""));
  const RebuildComparison c = rebuild(data, size, name);
  if (!c.identical) throw std::runtime_error(name + ": " + c.difference + ": not the map its own boxes build");
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.3f", c.seconds);
  p.checked = std::string(kChecked) + "header, checksums, indices, geometry and rebuild, as eodmc verify does (the map its " +
              std::to_string(c.obstacleNodes) + (c.obstacleNodes == 1 ? " obstacle node" : " obstacle nodes") +
              " and recorded options build is identical, " + seconds + " s)";
  return p;
}

}  // namespace eodmc::cli
