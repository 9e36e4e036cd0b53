// The fuzz targets' check of a promise: when it is broken, print what was promised and trap, so
// that libFuzzer saves the input as a crash (fuzz/run.sh looks for "violated:"). A target
// defines FUZZ_TARGET, its name in the message, before including this.
#pragma once

#include <cstdio>

#ifndef FUZZ_TARGET
#error "define FUZZ_TARGET (the target's name) before including fuzz_check.hpp"
#endif

#define FUZZ_CHECK(cond, what)                                            \
  do {                                                                    \
    if (!(cond)) {                                                        \
      std::fprintf(stderr, "%s: violated: %s\n", FUZZ_TARGET, what);      \
      __builtin_trap();                                                   \
    }                                                                     \
  } while (0)
