// libFuzzer target for the request parser of `eodmc view` (compiler/tools/eodmc/http_request.hpp),
// docs/fuzzing.md. The input is the bytes a connection received. Besides no crash, no sanitizer
// report and no read outside the input (it is copied into a buffer of exactly its size), the
// parser must keep the promises the server relies on, checked with the default limits and with
// small ones (so that short inputs reach the limits too):
//   - a Complete head is decided by its own bytes: the head alone, and the head followed by
//     other bytes, give the same request; and every proper prefix of it is Incomplete, since
//     the server parses again after reads that split the head anywhere;
//   - a Complete request is well formed: a token method, a path from '/', a head ending in the
//     blank line within the limit;
//   - an Invalid answer stays Invalid whatever follows, with a status the server knows.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "http_request.hpp"

#define FUZZ_TARGET "http_request_fuzzer"
#include "fuzz_check.hpp"

namespace {

using eodmc::cli::HttpParse;
using eodmc::cli::HttpRequest;
using eodmc::cli::HttpRequestLimits;
using eodmc::cli::parseHttpRequest;

bool sameRequest(const HttpRequest& a, const HttpRequest& b) {
  return a.method == b.method && a.path == b.path && a.query == b.query && a.minorVersion == b.minorVersion &&
         a.hasHost == b.hasHost && a.host == b.host && a.headBytes == b.headBytes;
}

void checkComplete(std::string_view bytes, const HttpParse& p, const HttpRequestLimits& limits) {
  const HttpRequest& r = p.request;
  FUZZ_CHECK(r.headBytes >= 4 && r.headBytes <= bytes.size() && r.headBytes <= limits.maxHeadBytes, "the head lies within the input and the limit");
  FUZZ_CHECK(bytes.substr(r.headBytes - 4, 4) == "\r\n\r\n", "a complete head ends in a blank line");
  FUZZ_CHECK(!r.method.empty() && r.method.find_first_of(" \t\r\n:/") == std::string::npos, "the method is a token");
  FUZZ_CHECK(!r.path.empty() && r.path[0] == '/' && r.path.size() + r.query.size() <= limits.maxTargetBytes, "the path starts with '/' within the limit");
  for (const char c : r.path + r.query) FUZZ_CHECK(static_cast<unsigned char>(c) > 0x20 && c != 0x7f && c != '#', "the target is visible ASCII");
  FUZZ_CHECK(r.path.find('?') == std::string::npos, "the path stops at '?'");
  FUZZ_CHECK(r.minorVersion >= 0 && r.minorVersion <= 9, "HTTP/1.d");
  FUZZ_CHECK(r.hasHost || r.minorVersion == 0, "HTTP/1.1 needs Host");
  FUZZ_CHECK(r.host.find_first_of(" \t\r\n/@") == std::string::npos, "the host is a host");

  const std::string_view head = bytes.substr(0, r.headBytes);
  const HttpParse alone = parseHttpRequest(head, limits);
  FUZZ_CHECK(alone.state == HttpParse::State::Complete && sameRequest(alone.request, r), "the head alone gives the same request");
  const std::string more = std::string(head) + "GET /other HTTP/1.1\r\nHost: x\r\n\r\n";
  const HttpParse followed = parseHttpRequest(more, limits);
  FUZZ_CHECK(followed.state == HttpParse::State::Complete && sameRequest(followed.request, r), "bytes after the head change nothing");
  // Every proper prefix when the head is short; otherwise 64 spread over it and the last 16.
  const size_t n = head.size();
  auto prefixIsIncomplete = [&](size_t k) {
    FUZZ_CHECK(parseHttpRequest(head.substr(0, k), limits).state == HttpParse::State::Incomplete,
               "every proper prefix of a complete head is incomplete");
  };
  if (n <= 512) {
    for (size_t k = 0; k < n; ++k) prefixIsIncomplete(k);
  } else {
    for (size_t k = 0; k < n; k += n / 64) prefixIsIncomplete(k);
    for (size_t k = n - 16; k < n; ++k) prefixIsIncomplete(k);
  }
}

void checkInvalid(std::string_view bytes, const HttpParse& p, const HttpRequestLimits& limits) {
  FUZZ_CHECK(p.status == 400 || p.status == 414 || p.status == 431 || p.status == 505, "a status the server answers");
  FUZZ_CHECK(!p.reason.empty() && p.reason.find_first_of("\r\n") == std::string::npos, "a one-line reason");
  for (const char* tail : {"\r\n\r\n", "\n", "a"})
    FUZZ_CHECK(parseHttpRequest(std::string(bytes) + tail, limits).state == HttpParse::State::Invalid,
               "what is refused stays refused whatever follows");
}

void parseAndCheck(std::string_view bytes, const HttpRequestLimits& limits) {
  const HttpParse p = parseHttpRequest(bytes, limits);
  if (p.state == HttpParse::State::Complete) checkComplete(bytes, p, limits);
  if (p.state == HttpParse::State::Invalid) checkInvalid(bytes, p, limits);
  if (p.state == HttpParse::State::Incomplete)
    FUZZ_CHECK(bytes.size() < limits.maxHeadBytes, "an incomplete head is within the limit");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // A buffer of exactly the input's size, so that ASan sees a read one byte past it.
  char* copy = static_cast<char*>(std::malloc(size == 0 ? 1 : size));
  if (size > 0) std::memcpy(copy, data, size);
  const std::string_view bytes(copy, size);
  parseAndCheck(bytes, HttpRequestLimits{});
  HttpRequestLimits small;
  small.maxHeadBytes = 96;
  small.maxTargetBytes = 24;
  small.maxHeaders = 3;
  parseAndCheck(bytes, small);
  std::free(copy);
  return 0;
}
