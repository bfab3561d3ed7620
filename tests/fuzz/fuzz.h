// What every fuzzer shares: libFuzzer's entry point, and a check that aborts (a finding) with
// the reason. A fuzzer feeds bytes from outside to one parser and checks what it promises: a
// valid result, or the clear refusal its header documents; never a crash, a hang or a result out
// of its limits. tests/fuzz/README.md says how to run one longer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

#define FUZZ_CHECK(cond, what)                                                           \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::fprintf(stderr, "fuzz check failed: %s (%s:%d)\n", what, __FILE__, __LINE__); \
      std::abort();                                                                      \
    }                                                                                    \
  } while (0)
