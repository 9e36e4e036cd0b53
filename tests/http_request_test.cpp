// The request parser of `eodmc view` (compiler/tools/eodmc/http_request.hpp) on bytes: what it
// takes, what it refuses and with which status, and that every prefix of a request it takes
// is incomplete, never refused (the server parses again after each read).
#include <gtest/gtest.h>

#include <string>

#include "http_request.hpp"

namespace {

using eodmc::cli::HttpParse;
using eodmc::cli::parseHttpRequest;

const std::string kRequest = "GET /points.bin?x=1 HTTP/1.1\r\nHost: 127.0.0.1:8765\r\nUser-Agent: test\r\nAccept: */*\r\n\r\n";

TEST(HttpRequest, AWellFormedHeadIsTaken) {
  const HttpParse p = parseHttpRequest(kRequest + "trailing bytes");
  ASSERT_EQ(p.state, HttpParse::State::Complete) << p.reason;
  EXPECT_EQ(p.request.method, "GET");
  EXPECT_EQ(p.request.path, "/points.bin");
  EXPECT_EQ(p.request.query, "x=1");
  EXPECT_EQ(p.request.minorVersion, 1);
  EXPECT_TRUE(p.request.hasHost);
  EXPECT_EQ(p.request.host, "127.0.0.1:8765");
  EXPECT_EQ(p.request.headBytes, kRequest.size());
}

TEST(HttpRequest, EveryPrefixOfARequestIsIncomplete) {
  for (size_t n = 0; n < kRequest.size(); ++n)
    EXPECT_EQ(parseHttpRequest(kRequest.substr(0, n)).state, HttpParse::State::Incomplete) << n;
}

TEST(HttpRequest, HeaderNamesAreCaseInsensitiveAndValuesTrimmed) {
  const HttpParse p = parseHttpRequest("HEAD / HTTP/1.0\r\nhOsT: \t localhost:1 \t\r\n\r\n");
  ASSERT_EQ(p.state, HttpParse::State::Complete) << p.reason;
  EXPECT_EQ(p.request.method, "HEAD");
  EXPECT_EQ(p.request.host, "localhost:1");
  EXPECT_EQ(p.request.minorVersion, 0);
}

TEST(HttpRequest, HostIsNeededInHttp11AndTakenOnce) {
  EXPECT_EQ(parseHttpRequest("GET / HTTP/1.1\r\n\r\n").status, 400);
  const HttpParse old = parseHttpRequest("GET / HTTP/1.0\r\n\r\n");
  ASSERT_EQ(old.state, HttpParse::State::Complete);
  EXPECT_FALSE(old.request.hasHost);
  for (const char* second : {"Host", "host", "HOST"}) {
    const HttpParse p = parseHttpRequest(std::string("GET / HTTP/1.1\r\nHost: 127.0.0.1:1\r\n") + second + ": 127.0.0.1:1\r\n\r\n");
    EXPECT_EQ(p.state, HttpParse::State::Invalid) << second;
    EXPECT_EQ(p.status, 400) << second;
    EXPECT_EQ(p.reason, "more than one Host header");
  }
  EXPECT_EQ(parseHttpRequest("GET / HTTP/1.1\r\nHost: a b\r\n\r\n").status, 400);
  EXPECT_EQ(parseHttpRequest("GET / HTTP/1.1\r\nHost: user@evil\r\n\r\n").status, 400);
}

// Each malformed head with the status it gets.
TEST(HttpRequest, MalformedHeadsAreRefused) {
  const std::string host = "Host: h\r\n";
  const struct {
    std::string bytes;
    int status;
  } cases[] = {
      {"GET / HTTP/1.1\n" + host + "\r\n", 400},                          // bare LF
      {"GET / HTTP/1.1\r" + host, 400},                                   // bare CR
      {"GET / HTTP/1.1\r\n" + host + " folded\r\n\r\n", 400},              // obsolete line folding
      {"GET / HTTP/1.1\r\n" + host + "Name : v\r\n\r\n", 400},             // space before the colon
      {"GET / HTTP/1.1\r\n" + host + "NoColon\r\n\r\n", 400},
      {"GET / HTTP/1.1\r\n" + host + "X: a" + std::string(1, '\0') + "b\r\n\r\n", 400},
      {"GET / HTTP/1.1\r\n" + host + "X: \x7f\r\n\r\n", 400},
      {"GET / HTTP/1.1\r\n" + host + "Content-Length: 5\r\n\r\nhello", 400},
      {"GET / HTTP/1.1\r\n" + host + "Content-Length: 0\r\nContent-Length: 0\r\n\r\n", 400},
      {"GET / HTTP/1.1\r\n" + host + "Content-Length: -1\r\n\r\n", 400},
      {"GET / HTTP/1.1\r\n" + host + "Transfer-Encoding: chunked\r\n\r\n", 400},
      {"GET  / HTTP/1.1\r\n" + host + "\r\n", 400},                      // two spaces
      {"GET / HTTP/1.1 \r\n" + host + "\r\n", 400},
      {"G(T / HTTP/1.1\r\n" + host + "\r\n", 400},                        // not a token
      {"GET http://a/ HTTP/1.1\r\n" + host + "\r\n", 400},                // absolute-form
      {"GET * HTTP/1.1\r\n" + host + "\r\n", 400},
      {"GET /a#b HTTP/1.1\r\n" + host + "\r\n", 400},
      {"GET /\xff HTTP/1.1\r\n" + host + "\r\n", 400},
      {"GET / HTTP/1.10\r\n" + host + "\r\n", 400},
      {"GET / http/1.1\r\n" + host + "\r\n", 400},
      {"GET / HTTP/2.0\r\n" + host + "\r\n", 505},
      {"\r\n\r\nGET / HTTP/1.1\r\n" + host + "\r\n", 400},                // one empty line first is all
      {"GET /" + std::string(9000, 'a') + " HTTP/1.1\r\n" + host + "\r\n", 414},
      {"GET /" + std::string(9000, 'a'), 414},                            // known before the line ends
      {"GET / HTTP/1.1\r\n" + host + "X: " + std::string(17000, 'a'), 431},
      {"GET / HTTP/1.1\r\n" + std::string(16384 - 16, 'a'), 431},        // the limit reached, no end
  };
  for (const auto& c : cases) {
    const HttpParse p = parseHttpRequest(c.bytes);
    EXPECT_EQ(p.state, HttpParse::State::Invalid) << c.bytes.substr(0, 60);
    EXPECT_EQ(p.status, c.status) << c.bytes.substr(0, 60) << ": " << p.reason;
    EXPECT_FALSE(p.reason.empty());
  }
  std::string many = "GET / HTTP/1.1\r\n" + host;
  for (int i = 0; i < 100; ++i) many += "X: y\r\n";
  EXPECT_EQ(parseHttpRequest(many + "\r\n").status, 431);
}

TEST(HttpRequest, OneEmptyLineBeforeTheRequestIsSkipped) {
  const HttpParse p = parseHttpRequest("\r\nGET / HTTP/1.1\r\nHost: h\r\n\r\n");
  ASSERT_EQ(p.state, HttpParse::State::Complete) << p.reason;
  EXPECT_EQ(p.request.path, "/");
}

TEST(HttpRequest, AHeadOfExactlyTheLimitIsTaken) {
  const std::string start = "GET / HTTP/1.1\r\nHost: h\r\nX: ";
  const std::string head = start + std::string(16384 - start.size() - 4, 'a') + "\r\n\r\n";
  ASSERT_EQ(head.size(), 16384u);
  EXPECT_EQ(parseHttpRequest(head).state, HttpParse::State::Complete);
  const std::string over = start + std::string(16384 - start.size() - 3, 'a') + "\r\n\r\n";
  EXPECT_EQ(parseHttpRequest(over).status, 431);
}

}  // namespace
