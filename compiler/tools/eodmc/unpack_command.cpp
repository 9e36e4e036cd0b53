// eodmc unpack: restores the .eodm map of a zstd-packed file, byte for byte, verifying it in
// full before writing it.
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "eodm/eodm.hpp"
#include "eodmc/map_image.hpp"
#include "eodmc/zstd_packing.hpp"

namespace eodmc::cli {

namespace {

class UnpackCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    cmd.add_option("packed", input_, "zstd-packed map (eodmc pack, eodmc build --zstd)")->required();
    cmd.add_option("-o,--output", output_, "the .eodm file to write (replaced atomically)")->required();
  }

  int run() override {
    const Clock::time_point start = Clock::now();
    const AlignedBytes packed = readWholeFile(input_);
    const AlignedBytes bytes = unpackZstd(packed.data(), packed.size(), input_);
    eodm::Map::view(bytes.data(), bytes.size(), eodm::OpenOptions{eodm::Verify::Full, input_.c_str()});  // throws if damaged
    writeFileAtomically(output_, bytes.data(), bytes.size());
    std::printf("unpacked %s (%zu bytes) into %s (%zu bytes) in %.3f s\n", input_.c_str(), packed.size(),
                output_.c_str(), bytes.size(), secondsSince(start));
    return 0;
  }

 private:
  std::string input_, output_;
};

const Registration kUnpack{"unpack", "Unpack a zstd-packed map into a .eodm file",
                           [] { return std::make_unique<UnpackCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
