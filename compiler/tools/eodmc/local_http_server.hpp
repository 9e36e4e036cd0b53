// A small HTTP/1.1 server for `eodmc view`: GET (and HEAD) of a fixed set of paths, bound to
// 127.0.0.1 only, one request per connection. It serves files to the local browser and nothing
// else: no directory listing, no path from the request ever reaches the filesystem (the handler
// maps known names to contents).
//
// One thread and one poll() loop over non-blocking sockets, so no client waits for another
// (docs/cli.md, "eodmc view"): an idle connection, a slow sender or a slow reader holds only
// its own connection, and each is cut at a deadline for its whole request and its whole
// response. Memory per connection is bounded: its request head (at most
// HttpRequestLimits::maxHeadBytes) and its response head; bodies are the handler's, not copied.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace eodmc::cli {

struct HttpResponse {
  std::string contentType;
  std::string_view body;  // the handler's own bytes, which must outlive serve()
};

// How long and how many: the server's limits, in one place.
struct LocalHttpServerLimits {
  // From accept to the request head's blank line, however the bytes trickle in.
  std::chrono::milliseconds requestDeadline{5000};
  // From the request to the response's last byte: this, plus the body's size at the rate
  // below (a 240 MB body gets 10 + 229 s), however slowly the client reads.
  std::chrono::milliseconds responseDeadline{10000};
  size_t responseBytesPerSecond = size_t{1} << 20;
  // After the response, the client's leftover bytes are read and dropped for this long at most,
  // so that closing does not reset a connection whose response is still on its way.
  std::chrono::milliseconds lingerDeadline{1000};
  // Connections open at once. A new one beyond it closes one already answered, else the one that
  // has waited longest for its request; when every connection is sending a response, the new
  // one gets 503.
  size_t maxConnections = 64;
  // Bytes sent to one connection before the others get their turn.
  size_t sendSlice = size_t{1} << 20;
};

class LocalHttpServer {
 public:
  // Binds 127.0.0.1:port (0: any free port). Throws std::runtime_error naming the port.
  explicit LocalHttpServer(uint16_t port, const LocalHttpServerLimits& limits = {});
  ~LocalHttpServer();
  LocalHttpServer(const LocalHttpServer&) = delete;
  LocalHttpServer& operator=(const LocalHttpServer&) = delete;

  uint16_t port() const { return port_; }

  using Handler = std::function<std::optional<HttpResponse>(const std::string& path)>;

  // Answers requests until the process is stopped: `handler` gets the path (without the query
  // string) and gives the response, or nothing for 404.
  [[noreturn]] void serve(const Handler& handler);

 private:
  int fd_ = -1;
  uint16_t port_ = 0;
  LocalHttpServerLimits limits_;
};

}  // namespace eodmc::cli
