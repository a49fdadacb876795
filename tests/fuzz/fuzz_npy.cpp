// The .npy reader (io/npy.hpp): anything it accepts has a payload of exactly shape x dtype bytes,
// and writing it and reading it back gives the same dtype, shape and bytes.
#include "clearbag/core/errors.hpp"
#include "clearbag/io/npy.hpp"
#include "fuzz_util.hpp"

using namespace clearbag;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_file("in.npy", data, size);
  npy::Array a;
  try {
    a = npy::read(path);
  } catch (const InputError&) {
    return 0;  // refused with a message naming the file: the expected outcome for bad input
  }
  std::size_t n = 1;
  for (std::size_t d : a.shape) FUZZ_CHECK(!__builtin_mul_overflow(n, d, &n));
  FUZZ_CHECK(n <= npy::kMaxElements);
  FUZZ_CHECK(a.element_count() == n);
  FUZZ_CHECK(a.bytes.size() == n * npy::dtype_size(a.dtype));
  const std::string out = (fuzz::scratch_dir() / "out.npy").string();
  npy::write(out, a);
  const npy::Array b = npy::read(out);
  FUZZ_CHECK(b.dtype == a.dtype && b.shape == a.shape && b.bytes == a.bytes);
  return 0;
}
