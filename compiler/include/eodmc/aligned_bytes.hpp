// A compiled map's bytes in memory, 64-byte aligned so that eodm::Map::view reads them in place.
#pragma once

#include <cstddef>
#include <vector>

namespace eodmc {

class AlignedBytes {
 public:
  explicit AlignedBytes(size_t size = 0) : words_((size + 63) / 64), size_(size) {}
  unsigned char* data() { return reinterpret_cast<unsigned char*>(words_.data()); }
  const unsigned char* data() const { return reinterpret_cast<const unsigned char*>(words_.data()); }
  size_t size() const { return size_; }

 private:
  struct alignas(64) Block {
    unsigned char bytes[64];
  };
  std::vector<Block> words_;
  size_t size_;
};

}  // namespace eodmc
