// fuzz_check.h: OGSKEL_FUZZ_CHECK(cond) aborts with the failed condition, so
// libFuzzer records the input as a crash. Unlike assert() it stays on in
// release builds.
#pragma once

#include <cstdio>
#include <cstdlib>

#define OGSKEL_FUZZ_CHECK(cond)                                                    \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      std::fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                \
    }                                                                              \
  } while (0)
