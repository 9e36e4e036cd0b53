#include "tile_buckets.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "eodm/regular_file.hpp"
#include "eodmc/input_error.hpp"

namespace eodmc {

namespace {

[[noreturn]] void failWriting(const std::string& path, int error) {
  throw std::runtime_error(path + ": cannot write the bucket: " + std::strerror(error));
}

}  // namespace

std::string bucketPath(const std::string& dir, uint64_t bucket) { return dir + "/" + std::to_string(bucket) + ".pts"; }

BucketWriter::BucketWriter(std::string dir, size_t recordBytes, uint64_t bufferBytes)
    : dir_(std::move(dir)), recordBytes_(recordBytes), bufferBytes_(bufferBytes) {}

void BucketWriter::add(uint64_t bucket, const unsigned char* record) {
  std::vector<unsigned char>& b = buffers_[bucket];
  b.insert(b.end(), record, record + recordBytes_);
  buffered_ += recordBytes_;
  if (buffered_ >= bufferBytes_) flush();
}

void BucketWriter::flush() {
  for (auto& [bucket, buffer] : buffers_) {
    if (buffer.empty()) continue;
    const std::string path = bucketPath(dir_, bucket);
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) failWriting(path, errno);
    size_t done = 0;
    while (done < buffer.size()) {
      const ssize_t n = ::write(fd, buffer.data() + done, buffer.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int error = n < 0 ? errno : EIO;
        ::close(fd);
        failWriting(path, error);
      }
      done += static_cast<size_t>(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0) failWriting(path, errno);
    bytes_[bucket] += buffer.size();
  }
  buffers_.clear();  // the buffers' memory too, not only their contents
  buffered_ = 0;
}

void readBucket(const std::string& path, size_t recordBytes, uint64_t expectBytes,
                const std::function<void(const unsigned char* record, uint64_t byte)>& visit) {
  // Refused before a blocking open when it is not a regular file (eodm/regular_file.hpp).
  const eodm::RegularFile file = eodm::openRegularFile(path);
  if (file.fd < 0) throw InputError(file.error + " (the plan's bucket)");
  const int fd = file.fd;
  if (file.size != expectBytes) {
    const uint64_t size = file.size;
    ::close(fd);
    throw InputError(path + ": the plan's bucket holds " + std::to_string(size) + " bytes where the plan says " +
                     std::to_string(expectBytes) + ": damaged; make the plan again");
  }
  std::vector<unsigned char> chunk(recordBytes * ((size_t{1} << 20) / recordBytes));
  uint64_t at = 0;
  while (at < expectBytes) {
    const size_t want = static_cast<size_t>(std::min<uint64_t>(chunk.size(), expectBytes - at));
    size_t got = 0;
    while (got < want) {
      const ssize_t n = ::pread(fd, chunk.data() + got, want - got, static_cast<off_t>(at + got));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        ::close(fd);
        throw InputError(path + ": byte " + std::to_string(at + got) + ": cannot read the plan's bucket" +
                         (n < 0 ? std::string(": ") + std::strerror(errno) : std::string(" (cut short)")));
      }
      got += static_cast<size_t>(n);
    }
    for (size_t k = 0; k + recordBytes <= got; k += recordBytes) visit(chunk.data() + k, at + k);
    at += got;
  }
  ::close(fd);
}

}  // namespace eodmc
