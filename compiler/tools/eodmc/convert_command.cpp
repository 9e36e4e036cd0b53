// eodmc convert: any input eodmc build reads, written as a thesis .lin file.
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "command.hpp"
#include "compiled_map.hpp"
#include "lin_writer.hpp"
#include "map_input.hpp"
#include "octree.hpp"
#include "temporary_file.hpp"

namespace eodmc::cli {

namespace {

class ConvertCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    addInputFile(cmd, "input", input_, "any map eodmc build reads (.lin, .bt, .ot, .map, .yaml)", FileKind::SourceMap)->required();
    addOutputFile(cmd, "-o,--output", output_, "the .lin file to write (replaced atomically)")->required();
    cmd.add_option("--unknown", unknown_, "OctoMap and ROS maps: unknown space is free (default) or occupied")
        ->check(CLI::IsMember({"free", "occupied"}));
  }

  int run() override {
    const InputFormat format = inputFormatOf(input_);
    CompileOptions options;
    options.occupancy.unknown = unknown_ == "occupied" ? UnknownSpace::Occupied : UnknownSpace::Free;
    const MapInput in = readMapInput(input_, format, options);
    refuseOutputOverInputs(in.files, output_);
    const LeafSet leaves = buildOctree(in.list);
    std::ostringstream text;
    writeLin(leaves, in.list, text);
    const std::string s = text.str();
    writeFileAtomically(output_, reinterpret_cast<const unsigned char*>(s.data()), s.size());
    std::printf("wrote %s: levels %d, %llu black nodes (%zu bytes)\n", output_.c_str(), leaves.levels,
                static_cast<unsigned long long>(leaves.blackCount), s.size());
    return 0;
  }

 private:
  std::string input_, output_, unknown_ = "free";
};

const Registration kConvert{"convert", "Write any supported map as a thesis .lin octree list",
                            [] { return std::make_unique<ConvertCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
