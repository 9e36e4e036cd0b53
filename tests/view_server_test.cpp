// `eodmc view`'s server on 127.0.0.1 (compiler/tools/eodmc/local_http_server.hpp): no client
// waits for another (idle connections, a slow sender, a slow reader), a slow sender is cut at
// its request's deadline, duplicate Host headers are refused, and every response says nosniff.
// Of an atlas directory it serves the manifest and the tiles the manifest names, and nothing
// else of the directory (view_atlas.hpp). The binary is run as a user runs it, on a small map or
// atlas and a stand-in for the page's files (the server does not look inside them). Every wait
// is bounded; the bounds are generous sanity limits (seconds), far above what the server takes
// (milliseconds), never measurements.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "eodm/atlas.hpp"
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

// Sends `request` to 127.0.0.1:port on a new connection and returns all of the answer (5 s at most).
std::string exchangeWith(uint16_t port, const std::string& request) {
  Client c(port);
  EXPECT_TRUE(c.connected());
  EXPECT_TRUE(c.send(request));
  bool closed = false;
  const std::string answer = c.readAll(milliseconds(5000), &closed);
  EXPECT_TRUE(closed) << "the server did not finish its answer within 5 s";
  return answer;
}

// What every server of these tests is started on, in `dir`: stand-ins for the page's files in
// dir/web (returned), and the 16x16 map dir/m.lin.
fs::path writeServedFiles(const fs::path& dir) {
  const fs::path web = dir / "web";
  fs::create_directory(web);
  for (const char* name : {"index.html", "viewer.js", "viewer.css", "orbit_view.js", "eodm_wasm.js", "eodm_wasm.wasm"})
    std::ofstream(web / name) << "stand-in for " << name << "\n";
  std::ofstream(dir / "m.lin") << "4\n16 16 0\n2301 4\n0 2\n33 2\n";
  return web;
}

// Starts `eodmc view ARGS` and returns its port (0 when it did not start) from its first line,
// "eodmc view: MAP at http://127.0.0.1:PORT/ (Ctrl-C to stop)", read within a minute (a
// sanitizer build times a million points slowly).
uint16_t startView(const std::vector<std::string>& args, pid_t& pid) {
  int out[2];
  if (::pipe(out) != 0) return 0;
  std::vector<const char*> argv{EODMC_PATH, "view"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  argv.push_back(nullptr);
  pid = ::fork();
  if (pid < 0) return 0;
  if (pid == 0) {
    ::dup2(out[1], 1);
    ::close(out[0]);
    ::close(out[1]);
    ::execv(EODMC_PATH, const_cast<char* const*>(argv.data()));
    ::_exit(127);
  }
  ::close(out[1]);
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
  EXPECT_NE(at, std::string::npos) << "eodmc view printed: " << line;
  return at == std::string::npos ? 0 : static_cast<uint16_t>(std::stoi(line.substr(at + 10)));
}

void stopView(pid_t pid) {
  if (pid > 0) {
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
  }
}

// One `eodmc view` for the suite: a 16x16 map, a million timing points (a 16 MB points.bin, more
// than the socket buffers hold), a web folder of stand-in files.
class ViewServer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new eodm::test::ScratchDir();
    const fs::path web = writeServedFiles(scratch_->path());
    const auto built = scratch_->eodmc("build " + eodm::test::quote(*scratch_ / "m.lin") + " -o " +
                                       eodm::test::quote(*scratch_ / "m.eodm") + " -q");
    ASSERT_EQ(built.status, 0) << built.err;

    port_ = startView({(*scratch_ / "m.eodm").string(), "--port", "0", "--web-dir", web.string(), "--points", "1000000"},
                      pid_);
    ASSERT_NE(port_, 0);
  }

  static void TearDownTestSuite() {
    stopView(pid_);
    delete scratch_;
  }

  void SetUp() override {
    if (port_ == 0) GTEST_SKIP() << "eodmc view did not start";
  }

  static std::string host() { return "Host: 127.0.0.1:" + std::to_string(port_) + "\r\n"; }

  static std::string exchange(const std::string& request) { return exchangeWith(port_, request); }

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

// One `eodmc view` of an atlas for the suite: the 16x16 map above as 16 tiles of 4 voxels with a
// halo of 1, and in its directory, beside what the manifest names, a decoy: a tile's copy under
// a name the manifest does not give, and a file of notes.
class ViewAtlasServer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new eodm::test::ScratchDir();
    const fs::path web = writeServedFiles(scratch_->path());
    const auto built = scratch_->eodmc("atlas build " + eodm::test::quote(*scratch_ / "m.lin") + " -o " +
                                       eodm::test::quote(dir()) + " --tile-size 4 --halo 1 -q");
    ASSERT_EQ(built.status, 0) << built.err;
    const eodm::Atlas atlas = eodm::Atlas::open(dir().string());
    fs::copy_file(atlas.tilePath(0), dir() / "tiles" / (std::string(32, '0') + ".eodm"));
    std::ofstream(dir() / "notes.txt") << "not the atlas's\n";
    port_ = startView({dir().string(), "--port", "0", "--web-dir", web.string(), "--points", "1000"}, pid_);
  }

  static void TearDownTestSuite() {
    stopView(pid_);
    delete scratch_;
  }

  void SetUp() override {
    if (port_ == 0) GTEST_SKIP() << "eodmc view did not start";
  }

  static fs::path dir() { return *scratch_ / "m.atlas"; }
  static std::string get(const std::string& path) {
    return exchangeWith(port_, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port_) + "\r\n\r\n");
  }
  static std::string bodyOf(const std::string& answer) {
    const size_t at = answer.find("\r\n\r\n");
    return at == std::string::npos ? "" : answer.substr(at + 4);
  }

  static eodm::test::ScratchDir* scratch_;
  static pid_t pid_;
  static uint16_t port_;
};

eodm::test::ScratchDir* ViewAtlasServer::scratch_ = nullptr;
pid_t ViewAtlasServer::pid_ = -1;
uint16_t ViewAtlasServer::port_ = 0;

// The manifest and each tile file it names, byte for byte as in the directory, under atlas/ by
// their names there; every other file of the directory, and every other path, is 404.
TEST_F(ViewAtlasServer, ServesTheManifestAndTheTilesItNamesAndNothingElse) {
  const eodm::Atlas atlas = eodm::Atlas::open(dir().string());
  std::set<std::string> named{"manifest.eodm-atlas"};
  for (size_t i = 0; i < atlas.tileCount(); ++i) named.insert(fs::relative(atlas.tilePath(i), dir()).string());
  EXPECT_EQ(atlas.tileCount(), 16u);
  EXPECT_GT(named.size(), 2u);
  for (const std::string& name : named) {
    SCOPED_TRACE(name);
    const std::string answer = get("/atlas/" + name);
    EXPECT_TRUE(isOk(answer)) << answer.substr(0, 200);
    EXPECT_TRUE(contains(answer, "\r\nContent-Type: application/octet-stream\r\n"));
    EXPECT_TRUE(contains(answer, "\r\nX-Content-Type-Options: nosniff\r\n"));
    EXPECT_EQ(bodyOf(answer), eodm::test::slurpFile(dir() / name));
  }
  size_t others = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir())) {
    const std::string name = fs::relative(e.path(), dir()).string();
    if (named.count(name)) continue;
    SCOPED_TRACE(name);
    EXPECT_EQ(get("/atlas/" + name).rfind("HTTP/1.1 404 Not Found\r\n", 0), 0u);
    others += e.is_regular_file();
  }
  EXPECT_GE(others, 2u) << "the decoy tile and the notes";
  for (const char* path : {"/map.eodm", "/atlas", "/atlas/", "/atlas/tiles", "/atlas/tiles/", "/m.atlas/manifest.eodm-atlas",
                           "/atlas/manifest.eodm-atlas/", "/atlas//manifest.eodm-atlas", "/atlas/./manifest.eodm-atlas",
                           "/atlas/tiles/../manifest.eodm-atlas", "/atlas/../m.lin", "/atlas/%6danifest.eodm-atlas"}) {
    SCOPED_TRACE(path);
    const std::string answer = get(path);
    EXPECT_TRUE(answer.rfind("HTTP/1.1 404 ", 0) == 0 || answer.rfind("HTTP/1.1 400 ", 0) == 0) << answer;
  }
  // The page learns from native.json that it is to load an atlas, and the native time is the atlas's.
  const std::string native = get("/native.json");
  EXPECT_TRUE(contains(native, "\"map\": \"m.atlas\", \"atlas\": true, \"points\": 1000,")) << native;
  EXPECT_TRUE(isOk(get("/")));
}

// A broken atlas is refused before anything is served, naming the file at fault, with status 1
// and nothing on stdout: a damaged manifest or tile, a missing tile, a FIFO in a tile's place (not
// waited on), a link out of the directory, and a tile that alone would not fit the page's memory.
TEST(ViewAtlas, ABrokenAtlasIsRefusedNamingTheFile) {
  eodm::test::ScratchDir scratch;
  const fs::path web = writeServedFiles(scratch.path());
  const fs::path good = scratch / "good.atlas";
  const auto built = scratch.eodmc("atlas build " + eodm::test::quote(scratch / "m.lin") + " -o " + eodm::test::quote(good) +
                                   " --tile-size 4 --halo 1 -q");
  ASSERT_EQ(built.status, 0) << built.err;
  const std::string tile = fs::relative(eodm::Atlas::open(good.string()).tilePath(5), good).string();
  const std::string first = fs::relative(eodm::Atlas::open(good.string()).tilePath(0), good).string();
  auto flipByte = [](const fs::path& path, std::streamoff at) {  // at < 0: from the end
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    const std::ios::seekdir from = at < 0 ? std::ios::end : std::ios::beg;
    f.seekg(at, from);
    const char c = static_cast<char>(f.get() ^ 0x5a);
    f.seekp(at, from);
    f.put(c);
  };
  struct Case {
    const char* what;
    std::function<void(const fs::path&)> breakIt;
    std::string file;    // the path the message names, relative to the copy
    std::string reason;  // and part of what it says
    std::string options = "";
  };
  const Case cases[] = {
      {"a damaged manifest", [](const fs::path& d) { std::ofstream(d / "manifest.eodm-atlas", std::ios::app) << "x"; },
       "manifest.eodm-atlas", "fileSize"},
      {"the manifest's generation changed", [&](const fs::path& d) { flipByte(d / "manifest.eodm-atlas", 120); },
       "manifest.eodm-atlas", "header checksum"},
      {"a tile byte flipped", [&](const fs::path& d) { flipByte(d / tile, -1); }, tile, "content hash"},
      {"a missing tile", [&](const fs::path& d) { fs::remove(d / tile); }, tile, ""},
      {"a FIFO for a tile", [&](const fs::path& d) {
         fs::remove(d / tile);
         ASSERT_EQ(::mkfifo((d / tile).c_str(), 0600), 0);
       }, tile, "not a regular file"},
      {"a link out of the directory", [&](const fs::path& d) {
         fs::copy_file(d / tile, scratch / "elsewhere.eodm", fs::copy_options::overwrite_existing);
         fs::remove(d / tile);
         fs::create_symlink(scratch / "elsewhere.eodm", d / tile);
       }, tile, "outside the atlas directory"},
      {"a tile beyond --max-page-memory", [](const fs::path&) {}, first, "where --max-page-memory lets it hold 1 bytes of tiles",
       " --max-page-memory 1"},
  };
  int k = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const fs::path copy = scratch / ("broken" + std::to_string(k++) + ".atlas");
    fs::copy(good, copy, fs::copy_options::recursive);
    c.breakIt(copy);
    // `timeout`: a view that waited on the FIFO would fail here instead of holding the test.
    const auto r = scratch.shell("timeout 20 " + eodm::test::quote(EODMC_PATH) + " view " + eodm::test::quote(copy) +
                                 " --port 0 --web-dir " + eodm::test::quote(web) + c.options);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(r.err.rfind("eodmc: error: ", 0), 0u) << r.err;
    EXPECT_TRUE(contains(r.err, c.file.empty() ? copy.string() + ": " : (copy / c.file).string() + ": ")) << r.err;
    std::printf("%s: %s", c.what, r.err.c_str());
    EXPECT_TRUE(contains(r.err, c.reason)) << r.err;
  }
}

}  // namespace
