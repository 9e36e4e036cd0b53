// Running the eodmc binary from a test: a scratch directory per test and the captured exit
// status, stdout and stderr of one command.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#ifndef EODMC_PATH
#error "EODMC_PATH must name the eodmc binary"
#endif

namespace eodm::test {

namespace fs = std::filesystem;

struct RunResult {
  int status = -1;  // exit status, -1 if it did not exit normally
  std::string out, err;
};

inline std::string slurpFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Paths convert implicitly; the tests' own paths hold no quote characters.
inline std::string quote(const std::string& s) { return "'" + s + "'"; }

class ScratchDir {
 public:
  ScratchDir() {
    char tmpl[] = "/tmp/eodm_test_XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
  }
  ~ScratchDir() { fs::remove_all(dir_); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  fs::path operator/(const std::string& name) const { return dir_ / name; }
  const fs::path& path() const { return dir_; }

  // Runs eodmc with `args` (already quoted where needed), stdin from `stdinFile`.
  RunResult eodmc(const std::string& args, const fs::path& stdinFile = "/dev/null") const {
    return shell(quote(EODMC_PATH) + " " + args, stdinFile);
  }

  // Runs a shell command line (sh: lists, pipes, ulimit, kill and the like) as one group, its
  // stdin from `stdinFile`, its stdout and stderr captured.
  RunResult shell(const std::string& command, const fs::path& stdinFile = "/dev/null") const {
    const fs::path outFile = dir_ / ".stdout", errFile = dir_ / ".stderr";
    const std::string cmd = "{ " + command + "\n} <" + quote(stdinFile.string()) + " >" + quote(outFile.string()) +
                            " 2>" + quote(errFile.string());
    const int rc = std::system(cmd.c_str());
    RunResult r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = slurpFile(outFile);
    r.err = slurpFile(errFile);
    return r;
  }

 private:
  fs::path dir_;
};

}  // namespace eodm::test
