// eodmc unpack: restores the .eodm map of a zstd-packed file, byte for byte, streaming it into
// a temporary beside the output through a fixed buffer and checking it (Verify::Full; with
// --full also eodmc verify's rebuild: map_proof.hpp) before it takes the output's place. An
// output that is a device or FIFO is written in place, as every command writes one
// (temporary_file.hpp), from an unnamed scratch file checked first.
#include <sys/mman.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "input_checks.hpp"
#include "compiled_map.hpp"
#include "map_proof.hpp"
#include "memory_budget.hpp"
#include "temporary_file.hpp"
#include "map_file_io.hpp"

namespace eodmc::cli {

namespace {

class UnpackCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    addInputFile(cmd, "packed", input_, "zstd-packed map (eodmc pack, eodmc build --zstd)", FileKind::CompiledMap)->required();
    addOutputFile(cmd, "-o,--output", output_, "the .eodm file to write (replaced atomically)")->required();
    cmd.add_option("--max-size", maxSize_, "refuse a map that unpacks to more bytes than this (K/M/G/T)")
        ->capture_default_str();
    proof_.addToCommand(cmd, "eodmc unpack");
  }

  int run() override {
    const Clock::time_point start = Clock::now();
    uint64_t limit = 0;
    try {
      limit = parseByteSize(maxSize_);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("--max-size ") + e.what());
    }
    const uint64_t packedBytes = regularFileSize(input_);
    uint64_t size = 0;
    if (writesInPlace(output_)) {
      const std::unique_ptr<FILE, int (*)(FILE*)> scratch(std::tmpfile(), &std::fclose);
      if (!scratch) throw std::runtime_error(output_ + ": cannot create a scratch file: " + std::strerror(errno));
      size = unpackZstdToFile(input_, ::fileno(scratch.get()), limit);
      verified(::fileno(scratch.get()), size, [&](const unsigned char* data) { writeFileAtomically(output_, data, size); });
    } else {
      TemporaryFile tmp(output_);
      size = unpackZstdToFile(input_, tmp.fd(), limit);
      verified(tmp.fd(), size, [](const unsigned char*) {});
      tmp.commit();
    }
    std::printf("unpacked %s (%llu bytes) into %s (%llu bytes) in %.3f s\n", input_.c_str(),
                static_cast<unsigned long long>(packedBytes), output_.c_str(), static_cast<unsigned long long>(size),
                secondsSince(start));
    std::printf("%s\n", checked_.c_str());
    return 0;
  }

 private:
  // Maps the `size` unpacked bytes of `fd`, checks them where they lie (nothing holds the whole
  // map in memory) and hands them to `use`; throws if they are damaged.
  template <class Use>
  void verified(int fd, uint64_t size, Use use) {
    void* data = ::mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
    if (data == MAP_FAILED) throw std::runtime_error(output_ + ": cannot map the unpacked map: " + std::strerror(errno));
    try {
      checked_ = proof_.prove(static_cast<const unsigned char*>(data), size, input_).checked;
      use(static_cast<const unsigned char*>(data));
    } catch (...) {
      ::munmap(data, size);
      throw;
    }
    ::munmap(data, size);
  }

  std::string input_, output_;
  std::string maxSize_ = std::to_string(kDefaultMaxUnpackedSize >> 30) + "G";
  MapProof proof_;
  std::string checked_;  // what verified() checked, for the report
};

const Registration kUnpack{"unpack", "Unpack a zstd-packed map into a .eodm file",
                           [] { return std::make_unique<UnpackCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
