// eodmc pack: a .eodm map packed with zstd, for shipping and storage. The map is checked first
// as Verify::Full checks it, and with --full rebuilt as eodmc verify rebuilds it (map_proof.hpp),
// so a damaged map is never packed.
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "compiled_map.hpp"
#include "map_file_io.hpp"
#include "map_proof.hpp"

namespace eodmc::cli {

namespace {

class PackCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    addInputFile(cmd, "map", input_, ".eodm file to pack", FileKind::CompiledMap)->required();
    addOutputFile(cmd, "-o,--output", output_, "the packed file to write (replaced atomically), e.g. MAP.eodm.zst")
        ->required();
    cmd.add_option("--level", level_, "zstd level, 1 (fast) to 19 (small)")->check(CLI::Range(1, 19))->capture_default_str();
    proof_.addToCommand(cmd, "eodmc pack");
  }

  int run() override {
    const Clock::time_point start = Clock::now();
    const AlignedBytes bytes = proof_.read(input_);
    const MapProof::Proven proven = proof_.prove(bytes.data(), bytes.size(), input_);  // throws if damaged
    const AlignedBytes packed = packZstd(bytes.data(), bytes.size(), level_);
    writeFileAtomically(output_, packed.data(), packed.size());
    std::printf("packed %s (%zu bytes) into %s (%zu bytes, %.1f%%, ratio %.2f) in %.3f s\n", input_.c_str(),
                bytes.size(), output_.c_str(), packed.size(), 100.0 * packed.size() / bytes.size(),
                static_cast<double>(bytes.size()) / packed.size(), secondsSince(start));
    std::printf("%s\n", proven.checked.c_str());
    return 0;
  }

 private:
  std::string input_, output_;
  int level_ = 19;
  MapProof proof_;
};

const Registration kPack{"pack", "Pack a .eodm map with zstd", [] { return std::make_unique<PackCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
