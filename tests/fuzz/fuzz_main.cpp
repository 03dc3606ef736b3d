// libFuzzer driver: IBVS_FUZZ_ENTRY names the entry point of fuzz_entries.hpp (set per target
// in CMakeLists.txt). A contract violation aborts, so libFuzzer records the input as a crash.
#include <cstdio>
#include <cstdlib>

#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string violation = ibvs::fuzz::IBVS_FUZZ_ENTRY(data, size);
  if (!violation.empty()) {
    std::fprintf(stderr, "\n*** contract violation: %s\n", violation.c_str());
    std::abort();
  }
  return 0;
}
