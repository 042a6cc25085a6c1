// The libFuzzer binary of one target (HPMSEIS_FUZZ_ENTRY names its entry in entries.hpp).
// Uncaught exceptions, crashes and sanitizer reports abort; libFuzzer saves the input.
#include <cstddef>
#include <cstdint>

#include "fuzz/entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hpmseis::fuzz::HPMSEIS_FUZZ_ENTRY(data, size);
  return 0;
}
