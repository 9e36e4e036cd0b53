#include "local_http_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <chrono>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace eodmc::cli {

namespace {

void sendAll(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the browser went away: nothing to do
    data += n;
    size -= static_cast<size_t>(n);
  }
}

void respond(int fd, int code, const char* reason, const std::string& type, const std::string& body, bool head) {
  const std::string header = "HTTP/1.1 " + std::to_string(code) + " " + reason + "\r\nContent-Type: " + type +
                             "\r\nContent-Length: " + std::to_string(body.size()) +
                             "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
  sendAll(fd, header.data(), header.size());
  if (!head) sendAll(fd, body.data(), body.size());
}

// The request's head, up to the blank line: at most 16 KiB, within 5 s in all.
bool readHead(int fd, std::string& head) {
  char buf[4096];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (head.find("\r\n\r\n") == std::string::npos) {
    if (head.size() > 16384) return false;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd p{fd, POLLIN, 0};
    if (left.count() <= 0 || ::poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    head.append(buf, static_cast<size_t>(n));
  }
  return true;
}

}  // namespace

// The Host header names this server (127.0.0.1 or localhost, at its port): a page elsewhere
// whose name was rebound to 127.0.0.1 (DNS rebinding) is refused.
bool LocalHttpServer::fromThisHost(const std::string& head) const {
  const std::string port = ":" + std::to_string(port_);
  for (const char* host : {"127.0.0.1", "localhost"})
    for (const char* name : {"\r\nHost: ", "\r\nhost: "})
      if (head.find(std::string(name) + host + port + "\r\n") != std::string::npos) return true;
  return false;
}

LocalHttpServer::LocalHttpServer(uint16_t port) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("cannot open a socket: ") + std::strerror(errno));
  const int yes = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 16) != 0) {
    const int e = errno;
    ::close(fd_);
    throw std::runtime_error("cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(e));
  }
  socklen_t len = sizeof a;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
}

LocalHttpServer::~LocalHttpServer() {
  if (fd_ >= 0) ::close(fd_);
}

void LocalHttpServer::serve(const std::function<std::optional<HttpResponse>(const std::string& path)>& handler) {
  for (;;) {
    const int c = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (c < 0) {
      ::usleep(10000);  // out of descriptors, say: no busy loop
      continue;
    }
    // A browser that stops reading is dropped after 10 s, not waited for.
    const timeval limit{10, 0};
    ::setsockopt(c, SOL_SOCKET, SO_SNDTIMEO, &limit, sizeof limit);
    std::string head;
    if (readHead(c, head)) {
      // "GET /path?query HTTP/1.1"
      const size_t sp1 = head.find(' '), sp2 = head.find(' ', sp1 + 1);
      const std::string method = head.substr(0, sp1);
      std::string path = sp1 == std::string::npos || sp2 == std::string::npos ? "" : head.substr(sp1 + 1, sp2 - sp1 - 1);
      path = path.substr(0, path.find('?'));
      if (method != "GET" && method != "HEAD") {
        respond(c, 405, "Method Not Allowed", "text/plain", "only GET\n", false);
      } else if (!fromThisHost(head)) {
        respond(c, 403, "Forbidden", "text/plain", "only for 127.0.0.1 and localhost\n", false);
      } else if (const std::optional<HttpResponse> r = handler(path)) {
        respond(c, 200, "OK", r->contentType, r->body, method == "HEAD");
      } else {
        respond(c, 404, "Not Found", "text/plain", path + ": not here\n", method == "HEAD");
      }
    }
    ::close(c);
  }
}

}  // namespace eodmc::cli
