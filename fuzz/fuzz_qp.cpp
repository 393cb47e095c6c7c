// libFuzzer target: the .qp reader and the solver on arbitrary bytes (see qp_input_check.hpp for
// what must hold). Built and run by scripts/fuzz.sh (clang 14, -fsanitize=fuzzer,address,undefined).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "qp_input_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string problem =
      frugal::fuzz::check_qp_input(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!problem.empty()) {
    std::fprintf(stderr, "fuzz_qp: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
