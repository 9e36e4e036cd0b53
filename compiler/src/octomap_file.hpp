// An OctoMap file (.bt "binary", .ot "full") checked byte by byte before liboctomap reads it.
//
// The library's readers trust their input: a truncated stream leaves child bits uninitialised
// and a corrupt one can recurse past the 16 levels of the key space. So the header is parsed
// here as the library parses it (first line, then "id", "size", "res", "# comments", up to
// "data") and the node stream is walked to its end, counting nodes: a file that is not OctoMap,
// a truncated one, a bad header or an empty tree is an InputError naming the file. No
// dependency on liboctomap.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace eodmc {

enum class OctomapEncoding {
  Binary,  // .bt: "# Octomap OcTree binary file", two bits per child, occupied/free only
  Full,    // .ot: "# Octomap OcTree file", every node's value (log-odds, colour, ...)
};

struct OctomapFile {
  std::string name;   // the path, for messages
  std::string bytes;  // the whole file
  OctomapEncoding encoding = OctomapEncoding::Binary;
  std::string id;     // tree type from the header: "OcTree", "ColorOcTree", ...
  uint64_t nodes = 0; // node count the header declares (and the stream holds, when walked)
  double resolution = 0;
  size_t dataOffset = 0;  // first byte of the node stream
  // The node stream was walked. False only for a .ot tree type whose per-node payload this
  // checker does not know; liboctomap then reads it unchecked (the node count is still
  // compared afterwards).
  bool walked = false;
};

// Reads `path` and checks it as above. Throws InputError.
OctomapFile readOctomapFile(const std::string& path);

// The same for bytes already in memory; `name` is used in messages.
OctomapFile parseOctomapFile(std::string bytes, const std::string& name);

}  // namespace eodmc
