// `eodmc view`'s server on 127.0.0.1 (compiler/tools/eodmc/local_http_server.hpp): no client
// waits for another (idle connections, a slow sender, a slow reader), a slow sender is cut at
// its request's deadline, duplicate Host headers are refused, and every response says nosniff.
// The binary is run as a user runs it, on a small map and a stand-in for the page's files
// (the server does not look inside them). Every wait is bounded; the bounds are generous
// sanity limits (seconds), far above what the server takes (milliseconds), never measurements.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "eodmc_runner.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using eodm::test::contains;

// A socket connected to 127.0.0.1:port, closed with the object.
class Client {
 public:
  explicit Client(uint16_t port, int receiveBuffer = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (receiveBuffer > 0) ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receiveBuffer, sizeof receiveBuffer);
    // Connecting and sending give up after 5 s: a server that stops accepting fails the test
    // instead of holding it.
    const timeval limit{5, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_SNDTIMEO, &limit, sizeof limit);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(port);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~Client() { ::close(fd_); }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  bool connected() const { return connected_; }

  // The first bytes to arrive within `limit` (at most 4 KiB), without waiting for more.
  std::string readSome(milliseconds limit) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(limit.count())) <= 0) return "";
    char buf[4096];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<size_t>(n)) : "";
  }

  bool send(const std::string& bytes) {
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
      if (n <= 0) return false;
      done += static_cast<size_t>(n);
    }
    return true;
  }

  // What arrives until the server closes the connection, or `limit` passes (then `closed` is false).
  std::string readAll(milliseconds limit, bool* closed = nullptr) {
    std::string got;
    const auto deadline = Clock::now() + limit;
    for (;;) {
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now()).count();
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(std::max<long long>(left, 0))) <= 0) break;
      char buf[65536];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) {
        if (closed) *closed = true;
        return got;
      }
      got.append(buf, static_cast<size_t>(n));
    }
    if (closed) *closed = false;
    return got;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

// One `eodmc view` for the suite: a 16x16 map, a million timing points (a 16 MB points.bin, more
// than the socket buffers hold), a web folder of stand-in files.
class ViewServer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new eodm::test::ScratchDir();
    const fs::path web = *scratch_ / "web";
    fs::create_directory(web);
    for (const char* name : {"index.html", "viewer.js", "viewer.css", "orbit_view.js", "eodm_wasm.js", "eodm_wasm.wasm"})
      std::ofstream(web / name) << "stand-in for " << name << "\n";
    std::ofstream(*scratch_ / "m.lin") << "4\n16 16 0\n2301 4\n0 2\n33 2\n";
    const auto built = scratch_->eodmc("build " + eodm::test::quote(*scratch_ / "m.lin") + " -o " +
                                       eodm::test::quote(*scratch_ / "m.eodm") + " -q");
    ASSERT_EQ(built.status, 0) << built.err;

    int out[2];
    ASSERT_EQ(::pipe(out), 0);
    const std::string map = (*scratch_ / "m.eodm").string(), webDir = web.string();
    pid_ = ::fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      ::close(out[0]);
      ::close(out[1]);
      ::execl(EODMC_PATH, EODMC_PATH, "view", map.c_str(), "--port", "0", "--web-dir", webDir.c_str(), "--points",
              "1000000", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(out[1]);
    // "eodmc view: MAP at http://127.0.0.1:PORT/ (Ctrl-C to stop)", within a minute (a
    // sanitizer build times a million points slowly).
    std::string line;
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    while (line.find('\n') == std::string::npos && Clock::now() < deadline) {
      pollfd p{out[0], POLLIN, 0};
      if (::poll(&p, 1, 1000) <= 0) continue;
      char c[256];
      const ssize_t n = ::read(out[0], c, sizeof c);
      if (n <= 0) break;
      line.append(c, static_cast<size_t>(n));
    }
    ::close(out[0]);
    const size_t at = line.find("127.0.0.1:");
    ASSERT_NE(at, std::string::npos) << "eodmc view printed: " << line;
    port_ = static_cast<uint16_t>(std::stoi(line.substr(at + 10)));
  }

  static void TearDownTestSuite() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
    delete scratch_;
  }

  void SetUp() override {
    if (port_ == 0) GTEST_SKIP() << "eodmc view did not start";
  }

  static std::string host() { return "Host: 127.0.0.1:" + std::to_string(port_) + "\r\n"; }

  // Sends `request` on a new connection and returns all of the answer (5 s at most).
  static std::string exchange(const std::string& request) {
    Client c(port_);
    EXPECT_TRUE(c.connected());
    EXPECT_TRUE(c.send(request));
    bool closed = false;
    const std::string answer = c.readAll(milliseconds(5000), &closed);
    EXPECT_TRUE(closed) << "the server did not finish its answer within 5 s";
    return answer;
  }

  // `n` connections that send nothing, all connected within 10 s (each connect gives up after 5).
  static std::vector<std::unique_ptr<Client>> idleClients(int n) {
    std::vector<std::unique_ptr<Client>> idle;
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (static_cast<int>(idle.size()) < n && Clock::now() < deadline) {
      idle.push_back(std::make_unique<Client>(port_));
      if (!idle.back()->connected()) break;
    }
    EXPECT_EQ(idle.size(), static_cast<size_t>(n));
    for (const auto& c : idle) EXPECT_TRUE(c->connected());
    return idle;
  }

  static std::string get(const std::string& path) { return exchange("GET " + path + " HTTP/1.1\r\n" + host() + "\r\n"); }

  static eodm::test::ScratchDir* scratch_;
  static pid_t pid_;
  static uint16_t port_;
};

eodm::test::ScratchDir* ViewServer::scratch_ = nullptr;
pid_t ViewServer::pid_ = -1;
uint16_t ViewServer::port_ = 0;

bool isOk(const std::string& answer) { return answer.rfind("HTTP/1.1 200 OK\r\n", 0) == 0; }

TEST_F(ViewServer, ServesThePageTheMapAndNothingElse) {
  const std::string page = get("/");
  EXPECT_TRUE(isOk(page)) << page;
  EXPECT_TRUE(contains(page, "\r\n\r\nstand-in for index.html\n")) << page;
  EXPECT_TRUE(isOk(get("/map.eodm")));
  EXPECT_TRUE(isOk(get("/native.json?x")));
  EXPECT_EQ(get("/../m.lin").rfind("HTTP/1.1 404 Not Found\r\n", 0), 0u);
  const std::string head = exchange("HEAD /points.bin HTTP/1.1\r\n" + host() + "\r\n");
  EXPECT_TRUE(contains(head, "Content-Length: 16000000\r\n")) << head;
  EXPECT_EQ(head.size(), head.find("\r\n\r\n") + 4) << "HEAD sent a body";
}

TEST_F(ViewServer, TwentyIdleConnectionsDoNotDelayTheNextClient) {
  const auto idle = idleClients(20);
  const auto start = Clock::now();
  const std::string answer = get("/");  // 5 s at most; one connection at a time took 5 s per idle one
  const double waited = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_TRUE(isOk(answer)) << answer;
  std::printf("the next client's wait with 20 idle connections open: %.3f ms\n", waited * 1e3);
}

// More idle connections than the server keeps (64): the longest waiting are closed to make room.
TEST_F(ViewServer, IdleConnectionsBeyondTheCapDoNotLockClientsOut) {
  const auto idle = idleClients(100);
  const std::string answer = get("/viewer.js");
  EXPECT_TRUE(isOk(answer)) << answer;
}

TEST_F(ViewServer, ASlowSenderIsCutAtItsDeadlineAndBlocksNoOne) {
  Client slow(port_);
  ASSERT_TRUE(slow.connected());
  // One byte every 100 ms: this head would take 50 s; the request's deadline is 5 s in all.
  const std::string request = "GET / HTTP/1.1\r\n" + host() + "X-Slow: " + std::string(500, 'a') + "\r\n\r\n";
  bool cut = false;
  size_t sent = 0;
  const auto start = Clock::now();
  while (sent < request.size() && Clock::now() - start < std::chrono::seconds(30)) {
    if (!slow.send(request.substr(sent, 1))) {
      cut = true;
      break;
    }
    ++sent;
    if (sent == 20) {
      EXPECT_TRUE(isOk(get("/viewer.css")));  // served meanwhile
    }
    std::this_thread::sleep_for(milliseconds(100));
    bool closed = false;
    const std::string answer = slow.readAll(milliseconds(0), &closed);
    if (closed || !answer.empty()) {
      EXPECT_EQ(answer.rfind("HTTP/1.1 408 Request Timeout\r\n", 0), 0u) << answer;
      EXPECT_TRUE(contains(answer, "X-Content-Type-Options: nosniff\r\n")) << answer;
      cut = true;
      break;
    }
  }
  EXPECT_TRUE(cut) << "the slow sender was still connected after " << sent << " bytes";
  EXPECT_LT(sent, request.size());
}

TEST_F(ViewServer, ASlowReaderBlocksNoOne) {
  // A reader of the 16 MB points that takes nothing out of a small receive buffer.
  Client slow(port_, 4096);
  ASSERT_TRUE(slow.connected());
  ASSERT_TRUE(slow.send("GET /points.bin HTTP/1.1\r\n" + host() + "\r\n"));
  const std::string first = slow.readSome(milliseconds(5000));
  EXPECT_EQ(first.rfind("HTTP/1.1 200 OK\r\n", 0), 0u);
  for (const char* path : {"/", "/native.json", "/map.eodm"}) EXPECT_TRUE(isOk(get(path))) << path;
  // A second slow reader of the same bytes is served as well.
  Client second(port_, 4096);
  ASSERT_TRUE(second.send("GET /points.bin HTTP/1.1\r\n" + host() + "\r\n"));
  EXPECT_EQ(second.readSome(milliseconds(5000)).rfind("HTTP/1.1 200 OK\r\n", 0), 0u);
}

TEST_F(ViewServer, DuplicateHostHeadersAreRefused) {
  for (const char* second : {"Host", "host"}) {
    const std::string answer = exchange("GET / HTTP/1.1\r\n" + host() + second + ": 127.0.0.1:" + std::to_string(port_) + "\r\n\r\n");
    EXPECT_EQ(answer.rfind("HTTP/1.1 400 Bad Request\r\n", 0), 0u) << answer;
    EXPECT_TRUE(contains(answer, "more than one Host header")) << answer;
  }
  const std::string elsewhere = exchange("GET / HTTP/1.1\r\nHost: rebound.example:" + std::to_string(port_) + "\r\n\r\n");
  EXPECT_EQ(elsewhere.rfind("HTTP/1.1 403 Forbidden\r\n", 0), 0u) << elsewhere;
}

TEST_F(ViewServer, EveryResponseSaysNosniff) {
  const std::string port = std::to_string(port_);
  for (const std::string& request :
       {"GET / HTTP/1.1\r\n" + host() + "\r\n", "GET /eodm_wasm.wasm HTTP/1.1\r\n" + host() + "\r\n",
        "HEAD / HTTP/1.1\r\n" + host() + "\r\n", "GET /nothing HTTP/1.1\r\n" + host() + "\r\n",
        "POST / HTTP/1.1\r\n" + host() + "\r\n", "GET / HTTP/1.1\r\nHost: evil:" + port + "\r\n\r\n",
        std::string("GET / HTTP/1.1\n\n"), "GET / HTTP/3.0\r\n" + host() + "\r\n"}) {
    const std::string answer = exchange(request);
    const std::string head = answer.substr(0, answer.find("\r\n\r\n"));
    EXPECT_TRUE(contains(head, "\r\nX-Content-Type-Options: nosniff")) << request << " -> " << answer;
    EXPECT_TRUE(contains(head, "\r\nConnection: close")) << answer;
  }
}

}  // namespace
