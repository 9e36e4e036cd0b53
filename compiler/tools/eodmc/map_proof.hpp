// What eodmc proves of a map it is given, one helper for every command that proves it: verify,
// and install, pack, unpack and view, which take a map in and pass it on. The proof is verify's
// (docs/format.md, "What verify proves"):
//   - Verify::Full: the header and its checksum, every section's CRC-32C, the indices and the
//     geometry (the black set and every bound against the boxes), what `verify --quick` runs;
//   - the rebuild from the map's own boxes, compared byte for byte (map_rebuild.hpp), which alone
//     sees an encoding that lies consistently (candidate lists swapped between nodes, a face's
//     minimum raised).
// verify runs both unless --quick. install, pack, unpack and view run Verify::Full and, with
// --full, the rebuild too, and print one `checked` line saying which they ran
// (docs/cli.md, "What each command checks").
#pragma once

#include <CLI/CLI.hpp>
#include <cstddef>
#include <string>

#include "eodm/eodm.hpp"
#include "map_file_io.hpp"
#include "map_rebuild.hpp"
#include "max_memory_option.hpp"
#include "memory_watch.hpp"

namespace eodmc::cli {

class MapProof {
 public:
  // eodmc verify: --quick (skip the rebuild), --threads and --max-memory for the rebuild.
  void addToVerify(CLI::App& cmd);
  // install, pack, unpack, view: --full (run the rebuild too) and, with it, --threads and
  // --max-memory; the --help footer says what the command checks. `command` ("eodmc install")
  // names the rebuild in its memory messages.
  void addToCommand(CLI::App& cmd, const std::string& command);

  bool rebuilds() const { return verify_ ? !quick_ : full_; }
  // Reads the map the proof is about (readMapFile): a packed file is unpacked only within the
  // default cap of its bytes on disk when --max-memory is not given, and the caps below are then
  // those of the file as given, packed or not (map_rebuild.hpp).
  AlignedBytes read(const std::string& path);
  // The cap on the rebuild of a map of `mapBytes` (its unpacked size): --max-memory when given,
  // else defaultRebuildMemory of the file read() read (of `mapBytes` if none), so that what a
  // file can make the rebuild allocate is bounded by the file.
  uint64_t maxMemory(uint64_t mapBytes) const;
  // The MemoryWatch's wording for that cap, its messages after `stdoutPrefix` on stdout too.
  MemoryWatch::Wording wording(uint64_t mapBytes, const std::string& stdoutPrefix) const;

  // The rebuild of `data` (which passed Verify::Full) compared with it, on the --threads under
  // the estimate of maxMemory(size), with the progress line on a terminal. The caller holds the
  // MemoryWatch: verify one for a whole atlas.
  RebuildComparison rebuild(const unsigned char* data, size_t size, const std::string& name) const;

  // install, pack, unpack, view: Verify::Full of `data`, then with --full the rebuild under a
  // MemoryWatch. Throws (naming `name`) when either refuses; the returned map views `data`.
  struct Proven {
    eodm::Map map;
    std::string checked;  // the `checked` line, without its newline
  };
  Proven prove(const unsigned char* data, size_t size, const std::string& name) const;

 private:
  bool verify_ = false;  // added to verify: the rebuild unless --quick
  bool quick_ = false, full_ = false;
  int threads_ = 0;
  MaxMemoryOption maxMemory_;
  uint64_t fileBytes_ = 0;  // set by read(): the file's bytes on disk
  bool packed_ = false;
  std::string command_ = "eodmc verify";      // for the progress line
  std::string task_ = "eodmc verify's rebuild";
};

}  // namespace eodmc::cli
