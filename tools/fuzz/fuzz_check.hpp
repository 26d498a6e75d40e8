// Assertions of the fuzz targets: a broken invariant prints what failed and aborts, which
// libFuzzer (and the corpus replay driver) report as a crash with the input saved.
#pragma once

#include <cstdio>
#include <cstdlib>

//! Aborts with a message when cond is false (also in release builds).
#define FUZZ_CHECK(cond, what)                                                                      \
  do {                                                                                              \
    if (!(cond)) {                                                                                  \
      std::fprintf(stderr, "FUZZ_CHECK failed: %s (%s:%d): %s\n", #cond, __FILE__, __LINE__, what); \
      std::abort();                                                                                 \
    }                                                                                               \
  } while (0)
