// The HTTP/1.x request head `eodmc view` accepts (RFC 9112, section 2-3 and 5), read from the
// bytes a connection has received so far: a pure function, no I/O, no state, so that the server
// calls it after every read and fuzz/http_request_fuzzer.cpp and the tests call it on any bytes.
//
// Strict where leniency has been a way in: lines end in CR LF (a bare CR or LF is refused, as
// is a folded header line), a header name is a token with no space before its colon, a value
// holds no control character, and at most one Host, Content-Length or Transfer-Encoding is
// taken, so no two readers of the same bytes can disagree about them. A request may not carry a
// body (the server only answers GET and HEAD, and closes every connection after one answer).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace eodmc::cli {

struct HttpRequest {
  std::string method;  // a token, as sent (methods are case-sensitive)
  std::string path;    // the request target up to '?', starting with '/', not percent-decoded
  std::string query;   // after '?', without it ("" when none)
  int minorVersion = 1;  // HTTP/1.minor
  bool hasHost = false;
  std::string host;        // the Host header's value, without surrounding spaces
  size_t headBytes = 0;    // the head's length, through its blank line
};

struct HttpRequestLimits {
  size_t maxHeadBytes = 16384;  // the whole head, request line and headers; beyond: 431
  size_t maxTargetBytes = 8192; // the request target; beyond: 414
  size_t maxHeaders = 100;      // header lines; beyond: 431
};

struct HttpParse {
  enum class State { Incomplete, Complete, Invalid };
  State state = State::Incomplete;
  HttpRequest request;  // when Complete
  int status = 0;       // when Invalid: the status to answer (400, 414, 431 or 505)
  std::string reason;   // when Invalid: what is wrong, one line, for the response body
};

// `bytes` is everything received so far on the connection. Incomplete: the head is a valid
// prefix of a request and within the limits, so more bytes may complete it; Complete: the head
// ends at request.headBytes (bytes after it are not looked at); Invalid: no more bytes can make
// it a request this server takes. Linear in bytes.size(); reads nothing outside `bytes`.
HttpParse parseHttpRequest(std::string_view bytes, const HttpRequestLimits& limits = {});

}  // namespace eodmc::cli
