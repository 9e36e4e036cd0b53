#include "local_http_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include "http_request.hpp"

namespace eodmc::cli {

namespace {

using Clock = std::chrono::steady_clock;

// The statuses this server answers, with their reason phrases (RFC 9110, section 15).
struct StatusLine {
  int code;
  const char* reason;
};
constexpr StatusLine kStatuses[] = {
    {200, "OK"},           {400, "Bad Request"},         {403, "Forbidden"},
    {404, "Not Found"},    {405, "Method Not Allowed"},  {408, "Request Timeout"},
    {414, "URI Too Long"}, {431, "Request Header Fields Too Large"},
    {503, "Service Unavailable"}, {505, "HTTP Version Not Supported"},
};

const char* reasonOf(int code) {
  for (const StatusLine& s : kStatuses)
    if (s.code == code) return s.reason;
  return "Error";
}

// The head of every response: its type and length, and that it is not to be cached, sniffed as
// another type than the one given, or read by a page of another origin (the viewer's page is
// served from here, so its own requests are same-origin). One request per connection.
std::string responseHead(int code, const std::string& type, size_t length, const char* extra = "") {
  return "HTTP/1.1 " + std::to_string(code) + " " + reasonOf(code) + "\r\nContent-Type: " + type +
         "\r\nContent-Length: " + std::to_string(length) +
         "\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nCross-Origin-Resource-Policy: same-origin\r\n" +
         extra + "Connection: close\r\n\r\n";
}

std::string plainResponse(int code, const std::string& text, const char* extra = "") {
  return responseHead(code, "text/plain; charset=utf-8", text.size(), extra) + text;
}

// The Host header names this server (127.0.0.1 or localhost, at its port): a page elsewhere
// whose name was rebound to 127.0.0.1 (DNS rebinding) is refused.
bool namesThisServer(const std::string& host, uint16_t port) {
  const size_t colon = host.rfind(':');
  std::string name = host.substr(0, colon);
  for (char& c : name) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  const bool portMatches = colon == std::string::npos ? port == 80 : host.substr(colon + 1) == std::to_string(port);
  return portMatches && (name == "127.0.0.1" || name == "localhost");
}

struct Connection {
  enum class Phase { Reading, Writing, Draining };
  int fd = -1;  // -1 once closed; swept from the list at the next turn of the loop
  Phase phase = Phase::Reading;
  Clock::time_point accepted, deadline;
  std::string in;         // the request so far, at most HttpRequestLimits::maxHeadBytes
  std::string head;       // the response's head, and an error's text
  std::string_view body;  // the handler's bytes
  size_t sent = 0;        // of head, then body
};

class ServeLoop {
 public:
  ServeLoop(int listener, uint16_t port, const LocalHttpServerLimits& limits, const LocalHttpServer::Handler& handler)
      : listener_(listener), port_(port), limits_(limits), handler_(handler) {}

  [[noreturn]] void run() {
    std::vector<pollfd> fds;
    for (;;) {
      const Clock::time_point now = Clock::now();
      expire(now);
      connections_.erase(std::remove_if(connections_.begin(), connections_.end(),
                                        [](const std::unique_ptr<Connection>& c) { return c->fd < 0; }),
                         connections_.end());
      fds.clear();
      const bool accepting = now >= acceptPausedUntil_;
      fds.push_back({listener_, static_cast<short>(accepting ? POLLIN : 0), 0});
      Clock::time_point next = accepting ? Clock::time_point::max() : acceptPausedUntil_;
      for (const auto& c : connections_) {
        fds.push_back({c->fd, static_cast<short>(c->phase == Connection::Phase::Writing ? POLLOUT : POLLIN), 0});
        next = std::min(next, c->deadline);
      }
      int timeout = -1;
      if (next != Clock::time_point::max()) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count() + 1;
        timeout = static_cast<int>(std::clamp<long long>(left, 0, INT_MAX));
      }
      if (::poll(fds.data(), fds.size(), timeout) < 0) {
        if (errno != EINTR) ::usleep(10000);  // out of memory, say: no busy loop
        continue;
      }
      const Clock::time_point after = Clock::now();
      for (size_t i = 0; i < connections_.size(); ++i) {
        Connection& c = *connections_[i];
        if (c.fd < 0 || fds[i + 1].revents == 0) continue;
        if (c.phase == Connection::Phase::Writing)
          write(c, after);
        else
          read(c, after);
      }
      if (fds[0].revents & POLLIN) acceptNew(after);
    }
  }

 private:
  void close(Connection& c) {
    if (c.fd >= 0) ::close(c.fd);
    c.fd = -1;
    --open_;
  }

  // Deadlines: a request not complete in time gets 408 (if it began at all), a response not
  // delivered in time is cut, and lingering ends.
  void expire(Clock::time_point now) {
    for (const auto& c : connections_) {
      if (c->fd < 0 || now < c->deadline) continue;
      if (c->phase == Connection::Phase::Reading && !c->in.empty()) {
        const std::string late = plainResponse(408, "the request did not arrive in time\n");
        (void)::send(c->fd, late.data(), late.size(), MSG_NOSIGNAL | MSG_DONTWAIT);  // best effort
      }
      close(*c);
    }
  }

  void acceptNew(Clock::time_point now) {
    for (int k = 0; k < 16; ++k) {  // a few per turn, so that the connections open get theirs
      const int fd = ::accept4(listener_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) {
        if (errno == EINTR || errno == ECONNABORTED) continue;
        // Out of descriptors or memory: wait a little instead of polling a ready listener in a loop.
        if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM)
          acceptPausedUntil_ = now + std::chrono::milliseconds(100);
        return;
      }
      if (open_ >= limits_.maxConnections && !closeLongestWaiting()) {
        const std::string busy = plainResponse(503, "too many connections; try again\n", "Retry-After: 1\r\n");
        (void)::send(fd, busy.data(), busy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);  // best effort
        ::close(fd);
        continue;
      }
      auto c = std::make_unique<Connection>();
      c->fd = fd;
      c->accepted = now;
      c->deadline = now + limits_.requestDeadline;
      connections_.push_back(std::move(c));
      ++open_;
    }
  }

  // Makes room for a new connection by closing one already answered (lingering), else the one
  // that has waited longest for its request (an idle one, most likely); false when every
  // connection is being answered.
  bool closeLongestWaiting() {
    Connection* oldest = nullptr;
    for (const auto& c : connections_) {
      if (c->fd < 0) continue;
      if (c->phase == Connection::Phase::Draining) {
        close(*c);
        return true;
      }
      if (c->phase == Connection::Phase::Reading && (oldest == nullptr || c->accepted < oldest->accepted)) oldest = c.get();
    }
    if (oldest == nullptr) return false;
    close(*oldest);
    return true;
  }

  void read(Connection& c, Clock::time_point now) {
    char buf[4096];
    for (;;) {
      size_t room = sizeof buf;
      if (c.phase == Connection::Phase::Reading) room = std::min(room, requestLimits_.maxHeadBytes - c.in.size());
      const ssize_t n = ::recv(c.fd, buf, room, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
      if (n <= 0) {  // the client went away, or closed its side before its request was complete
        close(c);
        return;
      }
      if (c.phase == Connection::Phase::Draining) continue;  // leftovers after the response: dropped
      c.in.append(buf, static_cast<size_t>(n));
      // The head can only have become complete, or wrong, where a line ended, or when it
      // reached the limit: parsing only then keeps the work per connection bounded.
      if (std::memchr(buf, '\n', static_cast<size_t>(n)) == nullptr && c.in.size() < requestLimits_.maxHeadBytes)
        continue;
      const HttpParse p = parseHttpRequest(c.in, requestLimits_);
      if (p.state == HttpParse::State::Incomplete) continue;
      if (p.state == HttpParse::State::Invalid)
        respond(c, plainResponse(p.status, p.reason + "\n"), {}, now);
      else
        answer(c, p.request, now);
      return;
    }
  }

  void answer(Connection& c, const HttpRequest& r, Clock::time_point now) {
    if (r.method != "GET" && r.method != "HEAD") {
      respond(c, plainResponse(405, "only GET and HEAD\n", "Allow: GET, HEAD\r\n"), {}, now);
    } else if (!r.hasHost || !namesThisServer(r.host, port_)) {
      respond(c, plainResponse(403, "only for 127.0.0.1 and localhost\n"), {}, now);
    } else if (const std::optional<HttpResponse> found = handler_(r.path)) {
      const std::string head = responseHead(200, found->contentType, found->body.size());
      respond(c, head, r.method == "HEAD" ? std::string_view() : found->body, now);
    } else {
      const std::string text = r.path + ": not here\n";
      respond(c, r.method == "HEAD" ? responseHead(404, "text/plain; charset=utf-8", text.size()) : plainResponse(404, text), {}, now);
    }
  }

  void respond(Connection& c, std::string head, std::string_view body, Clock::time_point now) {
    c.phase = Connection::Phase::Writing;
    c.in = std::string();  // the request is not needed any more
    c.head = std::move(head);
    c.body = body;
    c.sent = 0;
    const double seconds = static_cast<double>(c.head.size() + body.size()) / static_cast<double>(limits_.responseBytesPerSecond);
    c.deadline = now + limits_.responseDeadline + std::chrono::milliseconds(static_cast<long long>(seconds * 1000));
    write(c, now);
  }

  void write(Connection& c, Clock::time_point now) {
    size_t budget = limits_.sendSlice;
    while (budget > 0) {
      const size_t total = c.head.size() + c.body.size();
      if (c.sent == total) {  // all sent: read what the client still sends until it closes
        ::shutdown(c.fd, SHUT_WR);
        c.phase = Connection::Phase::Draining;
        c.head = std::string();
        c.deadline = now + limits_.lingerDeadline;
        return;
      }
      const bool inHead = c.sent < c.head.size();
      const char* from = inHead ? c.head.data() + c.sent : c.body.data() + (c.sent - c.head.size());
      const size_t left = inHead ? c.head.size() - c.sent : total - c.sent;
      const ssize_t n = ::send(c.fd, from, std::min(left, budget), MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
      if (n <= 0) {  // the client went away
        close(c);
        return;
      }
      c.sent += static_cast<size_t>(n);
      budget -= static_cast<size_t>(n);
    }
  }

  const int listener_;
  const uint16_t port_;
  const LocalHttpServerLimits limits_;
  const HttpRequestLimits requestLimits_{};
  const LocalHttpServer::Handler& handler_;
  std::vector<std::unique_ptr<Connection>> connections_;
  size_t open_ = 0;
  Clock::time_point acceptPausedUntil_{};
};

}  // namespace

LocalHttpServer::LocalHttpServer(uint16_t port, const LocalHttpServerLimits& limits) : limits_(limits) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("cannot open a socket: ") + std::strerror(errno));
  const int yes = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, SOMAXCONN) != 0) {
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

void LocalHttpServer::serve(const Handler& handler) { ServeLoop(fd_, port_, limits_, handler).run(); }

}  // namespace eodmc::cli
