// libFuzzer target over the STL reader (core/mesh/io/stl_reader.h) and the soup -> mesh step:
// the input is the file. Checked beyond "no crash, no sanitizer report": soup_invariants.h.
#include <cstddef>
#include <cstdint>

#include "absl/strings/string_view.h"
#include "core/mesh/io/stl_reader.h"
#include "tests/fuzz/soup_invariants.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view bytes(reinterpret_cast<const char*>(data), size);
  graspd::fuzz::CheckSoup("stl_reader_fuzzer", graspd::ReadStl(bytes));
  return 0;
}
