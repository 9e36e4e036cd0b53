// eodmc install: puts a map in place of another that running planners may have mapped. The new
// map is checked as Verify::Full checks it (with --full, rebuilt as eodmc verify rebuilds it:
// map_proof.hpp), written beside the destination and renamed over it: a process that
// mapped the old file keeps reading the old file's pages (the kernel keeps them until it unmaps
// them), and every later open sees the new one. Copying over a mapped map in place instead (cp,
// a build straight to the path) truncates the pages under the reader, which then dies of
// SIGBUS (docs/embedding.md, "Processes").
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "compiled_map.hpp"
#include "map_file_io.hpp"
#include "map_proof.hpp"

namespace eodmc::cli {

namespace {

class InstallCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    addInputFile(cmd, "map", input_, "the new map: a .eodm file, or a packed one (unpacked on the way)", FileKind::CompiledMap)->required();
    addOutputFile(cmd, "destination", output_, "the map to replace (or create), atomically")->required();
    proof_.addToCommand(cmd, "eodmc install");
  }

  int run() override {
    const Clock::time_point start = Clock::now();
    const AlignedBytes bytes = proof_.read(input_);
    const MapProof::Proven proven = proof_.prove(bytes.data(), bytes.size(), input_);  // throws if damaged
    writeFileAtomically(output_, bytes.data(), bytes.size());
    std::printf("installed %s as %s (%zu bytes) in %.3f s\n", input_.c_str(), output_.c_str(), bytes.size(),
                secondsSince(start));
    std::printf("%s\n", proven.checked.c_str());
    return 0;
  }

 private:
  std::string input_, output_;
  MapProof proof_;
};

const Registration kInstall{"install", "Replace a map atomically, safe while planners have the old one mapped",
                            [] { return std::make_unique<InstallCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
