#include "http_request.hpp"

#include <cstring>

namespace eodmc::cli {

namespace {

// RFC 9110 5.6.2: the characters of a token (a method, a header name).
bool isTokenChar(unsigned char c) {
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || std::strchr("!#$%&'*+-.^_`|~", c) != nullptr;
}

bool isToken(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s)
    if (c == '\0' || !isTokenChar(static_cast<unsigned char>(c))) return false;
  return true;
}

// A field value's characters (RFC 9110 5.5): visible ASCII, obs-text, space and tab; no other
// control character (NUL, CR, LF, DEL ...).
bool isValueChar(unsigned char c) { return c == ' ' || c == '\t' || (c >= 0x21 && c != 0x7f); }

// A request target's characters: visible ASCII (RFC 3986 allows fewer; the handler compares the
// path with its own names, so anything else is simply not found).
bool isTargetChar(unsigned char c) { return c >= 0x21 && c <= 0x7e; }

// A Host value's characters: those of a uri-host (a name, an IPv4 address, a bracketed IPv6
// one, percent-encoded octets) and the port's colon and digits.
bool isHostChar(unsigned char c) {
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || std::strchr("-._~!$&'()*+,;=:[]%", c) != nullptr;
}

bool equalsIgnoringCase(std::string_view a, const char* b) {
  const size_t n = std::strlen(b);
  if (a.size() != n) return false;
  for (size_t i = 0; i < n; ++i) {
    char c = a[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != b[i]) return false;
  }
  return true;
}

std::string_view trimSpaces(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

HttpParse invalid(int status, std::string reason) {
  HttpParse p;
  p.state = HttpParse::State::Invalid;
  p.status = status;
  p.reason = std::move(reason);
  return p;
}

// "METHOD SP TARGET SP HTTP/1.d", one space each (RFC 9112 3).
HttpParse parseRequestLine(std::string_view line, const HttpRequestLimits& limits, HttpRequest& r) {
  const size_t sp1 = line.find(' ');
  const size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos)
    return invalid(400, "the request line is not METHOD TARGET HTTP-VERSION");
  const std::string_view method = line.substr(0, sp1), target = line.substr(sp1 + 1, sp2 - sp1 - 1),
                         version = line.substr(sp2 + 1);
  if (!isToken(method)) return invalid(400, "the method is not a token");
  if (target.size() > limits.maxTargetBytes) return invalid(414, "the request target is longer than " + std::to_string(limits.maxTargetBytes) + " bytes");
  if (target.empty() || target[0] != '/') return invalid(400, "the request target is not a path (origin-form, starting with '/')");
  for (const char c : target)
    if (!isTargetChar(static_cast<unsigned char>(c)) || c == '#')
      return invalid(400, "the request target holds a character a URI path or query cannot");
  if (version.size() != 8 || version.compare(0, 5, "HTTP/") != 0 || version[6] != '.' || version[5] < '0' ||
      version[5] > '9' || version[7] < '0' || version[7] > '9')
    return invalid(400, "the request line does not end in HTTP/1.0 or HTTP/1.1");
  if (version[5] != '1') return invalid(505, "only HTTP/1.x is served");
  r.method = std::string(method);
  const size_t q = target.find('?');
  r.path = std::string(target.substr(0, q));
  r.query = q == std::string_view::npos ? std::string() : std::string(target.substr(q + 1));
  r.minorVersion = version[7] - '0';
  return {};
}

// What a header line says about the request, in `seen`; an Invalid parse when it cannot be taken.
struct Seen {
  bool contentLength = false;
};

HttpParse parseHeaderLine(std::string_view line, HttpRequest& r, Seen& seen) {
  if (line[0] == ' ' || line[0] == '\t') return invalid(400, "a header line starts with white space (obsolete line folding)");
  const size_t colon = line.find(':');
  if (colon == std::string_view::npos) return invalid(400, "a header line has no colon");
  const std::string_view name = line.substr(0, colon);
  if (!isToken(name)) return invalid(400, "a header name is not a token (or has white space before its colon)");
  for (const char c : line.substr(colon + 1))
    if (!isValueChar(static_cast<unsigned char>(c))) return invalid(400, "a header value holds a control character");
  const std::string_view value = trimSpaces(line.substr(colon + 1));
  if (equalsIgnoringCase(name, "host")) {
    if (r.hasHost) return invalid(400, "more than one Host header");
    for (const char c : value)
      if (!isHostChar(static_cast<unsigned char>(c))) return invalid(400, "the Host header is not a host and port");
    r.hasHost = true;
    r.host = std::string(value);
  } else if (equalsIgnoringCase(name, "content-length")) {
    if (seen.contentLength) return invalid(400, "more than one Content-Length header");
    seen.contentLength = true;
    if (value.empty() || value.find_first_not_of("0123456789") != std::string_view::npos)
      return invalid(400, "Content-Length is not a number");
    if (value.find_first_not_of('0') != std::string_view::npos) return invalid(400, "a request with a body is not served");
  } else if (equalsIgnoringCase(name, "transfer-encoding")) {
    return invalid(400, "a request with a body (Transfer-Encoding) is not served");
  }
  return {};
}

}  // namespace

HttpParse parseHttpRequest(std::string_view bytes, const HttpRequestLimits& limits) {
  // Only the first maxHeadBytes can hold the head; a head not done within them is too large.
  const bool truncated = bytes.size() > limits.maxHeadBytes;
  const std::string_view head = truncated ? bytes.substr(0, limits.maxHeadBytes) : bytes;
  HttpRequest r;
  Seen seen;
  size_t pos = 0, lines = 0;
  bool requestLine = true;
  // RFC 9112 2.2: an empty line before the request line is ignored (one: more are refused, so
  // that a caller parsing again after each read does bounded work).
  if (head.size() >= 2 && head[0] == '\r' && head[1] == '\n') pos = 2;
  while (pos < head.size()) {
    // The next line, up to CR LF; a CR or LF alone is refused wherever it is.
    size_t end = pos;
    while (end < head.size() && head[end] != '\r' && head[end] != '\n') ++end;
    if (end < head.size() && head[end] == '\n') return invalid(400, "a line ends in LF without CR");
    if (end + 1 < head.size() && head[end + 1] != '\n') return invalid(400, "a CR not followed by LF");
    if (end + 1 >= head.size()) {  // the line is not complete yet
      if (requestLine) {
        const std::string_view partial = head.substr(pos, end - pos);
        const size_t sp1 = partial.find(' ');
        if (sp1 != std::string_view::npos && partial.substr(sp1 + 1).find(' ') == std::string_view::npos &&
            partial.size() - sp1 - 1 > limits.maxTargetBytes)
          return invalid(414, "the request target is longer than " + std::to_string(limits.maxTargetBytes) + " bytes");
      }
      break;
    }
    const std::string_view line = head.substr(pos, end - pos);
    pos = end + 2;
    if (requestLine) {
      HttpParse p = parseRequestLine(line, limits, r);
      if (p.state == HttpParse::State::Invalid) return p;
      requestLine = false;
      continue;
    }
    if (line.empty()) {  // the blank line: the head is complete
      if (!r.hasHost && r.minorVersion >= 1) return invalid(400, "an HTTP/1.1 request without a Host header");
      HttpParse p;
      p.state = HttpParse::State::Complete;
      r.headBytes = pos;
      p.request = std::move(r);
      return p;
    }
    if (++lines > limits.maxHeaders) return invalid(431, "more than " + std::to_string(limits.maxHeaders) + " header lines");
    HttpParse p = parseHeaderLine(line, r, seen);
    if (p.state == HttpParse::State::Invalid) return p;
  }
  if (truncated || head.size() == limits.maxHeadBytes)
    return invalid(431, "the request head is longer than " + std::to_string(limits.maxHeadBytes) + " bytes");
  return {};
}

}  // namespace eodmc::cli
