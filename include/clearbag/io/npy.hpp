#pragma once
/// Reading and writing NumPy .npy files (format 1.0 and 2.0, little-endian, C order).
///
/// Every check names the file and says what was expected and what was found: magic, version,
/// header, dtype, byte order, Fortran order, shape and payload size. Debian's xtensor ships a
/// reader (xtensor/xnpy.hpp), but its errors name neither the file nor the field, it accepts a
/// truncated payload silently in some versions, and it loads into xtensor containers we would only
/// copy into cv::Mat; so clearbag parses the small header itself.

#include <cstdint>
#include <string>
#include <vector>

namespace clearbag::npy {

/// Element types clearbag reads and writes, by NumPy dtype string.
enum class DType { kUint8, kUint16, kFloat32, kFloat64 };

/// The most elements an array read may have (2^32, a 4 GiB payload of bytes): a header claiming
/// more (or a shape whose product overflows) is refused before anything is allocated.
inline constexpr std::size_t kMaxElements = std::size_t(1) << 32;

/// "<u1", "<u2", "<f4", "<f8".
const char* dtype_descr(DType t);
std::size_t dtype_size(DType t);

/// An n-dimensional array as read from or written to an .npy file.
struct Array {
  DType dtype = DType::kUint8;
  std::vector<std::size_t> shape;
  std::vector<std::uint8_t> bytes;  ///< the payload, C order, little-endian

  std::size_t element_count() const;
  template <typename T>
  const T* data() const {
    return reinterpret_cast<const T*>(bytes.data());
  }
  template <typename T>
  T* data() {
    return reinterpret_cast<T*>(bytes.data());
  }
};

/// Reads an .npy file. Throws InputError naming the path on any problem, including a shape of more
/// than kMaxElements elements or a payload that is not exactly shape x dtype bytes, both checked
/// against the file's size before the payload is allocated.
Array read(const std::string& path);

/// Reads an .npy file and checks its dtype and number of dimensions (and any dimension given as
/// > 0 in `expected_shape`; 0 there means "any"). Throws InputError naming the path and field.
Array read_checked(const std::string& path, DType expected_dtype,
                   const std::vector<std::size_t>& expected_shape);

/// Writes an .npy file (format 1.0). Throws InputError when the payload size does not match the
/// shape or the file cannot be written.
void write(const std::string& path, const Array& array);

/// Shape as "(N, 36, 64, 3)".
std::string shape_string(const std::vector<std::size_t>& shape);

}  // namespace clearbag::npy
