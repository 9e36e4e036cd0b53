// A streamed atlas plan's buckets (docs/atlas.md, "Planned builds"): fixed-size point records
// sorted into one file per bucket, DIR/<bucket>.pts, without holding them. Records wait in
// per-bucket buffers; once the buffers hold `bufferBytes` together, each is appended to its file
// and emptied, so that memory is the buffers', whatever the cloud.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

namespace eodmc {

// DIR/<bucket>.pts
std::string bucketPath(const std::string& dir, uint64_t bucket);

class BucketWriter {
 public:
  BucketWriter(std::string dir, size_t recordBytes, uint64_t bufferBytes);
  void add(uint64_t bucket, const unsigned char* record);
  // Appends every buffer to its file (fsynced) and empties it. Throws std::runtime_error naming
  // the file that cannot be written.
  void flush();
  // The bytes each bucket's file holds (after flush()), buckets ascending; empty buckets absent.
  const std::map<uint64_t, uint64_t>& bytes() const { return bytes_; }

 private:
  std::string dir_;
  size_t recordBytes_;
  uint64_t bufferBytes_, buffered_ = 0;
  std::unordered_map<uint64_t, std::vector<unsigned char>> buffers_;
  std::map<uint64_t, uint64_t> bytes_;
};

// Reads a bucket file in chunks of about 1 MiB, calling visit(record, byte) for each record and
// where it starts. Throws InputError naming the file when it is missing or does not hold
// exactly `expectBytes` (the plan's count: a bucket cut short or grown is refused whole).
void readBucket(const std::string& path, size_t recordBytes, uint64_t expectBytes,
                const std::function<void(const unsigned char* record, uint64_t byte)>& visit);

}  // namespace eodmc
