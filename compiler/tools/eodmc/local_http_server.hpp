// A minimal HTTP/1.1 server for `eodmc view`: GET (and HEAD) of a fixed set of paths, bound to
// 127.0.0.1 only, one request per connection, one connection at a time. It serves files to
// the local browser and nothing else: no directory listing, no path from the request ever
// reaches the filesystem (the handler maps known names to contents).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace eodmc::cli {

struct HttpResponse {
  std::string contentType;
  std::string body;
};

class LocalHttpServer {
 public:
  // Binds 127.0.0.1:port (0: any free port). Throws std::runtime_error naming the port.
  explicit LocalHttpServer(uint16_t port);
  ~LocalHttpServer();
  LocalHttpServer(const LocalHttpServer&) = delete;
  LocalHttpServer& operator=(const LocalHttpServer&) = delete;

  uint16_t port() const { return port_; }

  // Answers requests until the process is stopped: `handler` gets the path (without the query
  // string) and gives the response, or nothing for 404.
  [[noreturn]] void serve(const std::function<std::optional<HttpResponse>(const std::string& path)>& handler);

 private:
  bool fromThisHost(const std::string& head) const;

  int fd_ = -1;
  uint16_t port_ = 0;
};

}  // namespace eodmc::cli
