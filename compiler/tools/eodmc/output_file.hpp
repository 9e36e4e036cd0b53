// Where eodmc's CSV results go: stdout, a device or pipe written in place, or a regular file
// written as a temporary beside it and renamed into place only once complete (docs/cli.md, "No
// partial outputs").
#pragma once

#include <cstdio>
#include <memory>
#include <string>

#include "temporary_file.hpp"

namespace eodmc::cli {

// A regular file is written as a temporary beside it (TemporaryFile) that commit() puts in its
// place; without a commit (an error on the way, a signal) nothing of it is left. stdout ("-")
// and special files are written directly.
class Output {
 public:
  explicit Output(const std::string& path);
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;
  ~Output();

  FILE* get() const { return file_; }
  // True when what is written reaches its reader at once (stdout, a device or a pipe): there an
  // error part way leaves what was written, and a writer that can fail holds its rows back.
  bool direct() const { return !tmp_; }

  // Flushes and, for a regular file, syncs and renames it into place. Throws on any failure.
  void commit();

 private:
  void openTemporary();
  [[noreturn]] void fail(const char* what) const;

  std::string path_;
  std::unique_ptr<TemporaryFile> tmp_;  // none when writing directly
  FILE* file_ = nullptr;
};

}  // namespace eodmc::cli
