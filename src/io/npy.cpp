#include "clearbag/io/npy.hpp"

#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>

#include "clearbag/core/errors.hpp"

namespace clearbag::npy {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw InputError(path + ": " + what);
}

bool parse_descr(const std::string& descr, DType* out) {
  // '|u1' is how NumPy spells single bytes; '<' little-endian for the rest.
  if (descr == "|u1" || descr == "<u1")
    *out = DType::kUint8;
  else if (descr == "<u2")
    *out = DType::kUint16;
  else if (descr == "<f4")
    *out = DType::kFloat32;
  else if (descr == "<f8")
    *out = DType::kFloat64;
  else
    return false;
  return true;
}

}  // namespace

const char* dtype_descr(DType t) {
  switch (t) {
    case DType::kUint8:
      return "|u1";
    case DType::kUint16:
      return "<u2";
    case DType::kFloat32:
      return "<f4";
    case DType::kFloat64:
      return "<f8";
  }
  return "?";
}

std::size_t dtype_size(DType t) {
  switch (t) {
    case DType::kUint8:
      return 1;
    case DType::kUint16:
      return 2;
    case DType::kFloat32:
      return 4;
    case DType::kFloat64:
      return 8;
  }
  return 0;
}

std::size_t Array::element_count() const {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  return n;
}

std::string shape_string(const std::vector<std::size_t>& shape) {
  std::ostringstream os;
  os << "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) os << ", ";
    os << shape[i];
  }
  if (shape.size() == 1) os << ",";
  os << ")";
  return os.str();
}

Array read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open file (missing or unreadable)");
  in.seekg(0, std::ios::end);
  const std::streamoff file_size = in.tellg();
  in.seekg(0);

  char magic[6] = {};
  in.read(magic, 6);
  if (in.gcount() != 6 || std::memcmp(magic, "\x93NUMPY", 6) != 0)
    fail(path, "not an .npy file (expected magic \\x93NUMPY)");
  unsigned char version[2] = {};
  in.read(reinterpret_cast<char*>(version), 2);
  if (in.gcount() != 2) fail(path, "truncated before the format version");
  std::size_t header_len = 0;
  if (version[0] == 1) {
    unsigned char b[2] = {};
    in.read(reinterpret_cast<char*>(b), 2);
    if (in.gcount() != 2) fail(path, "truncated in the header length");
    header_len = b[0] | (b[1] << 8);
  } else if (version[0] == 2 || version[0] == 3) {
    unsigned char b[4] = {};
    in.read(reinterpret_cast<char*>(b), 4);
    if (in.gcount() != 4) fail(path, "truncated in the header length");
    header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<std::size_t>(b[3]) << 24);
  } else {
    fail(path, "unsupported .npy format version " + std::to_string(version[0]) + "." +
                   std::to_string(version[1]) + " (expected 1.0, 2.0 or 3.0)");
  }
  if (header_len > 1 << 20) fail(path, "implausible header length " + std::to_string(header_len));
  std::string header(header_len, '\0');
  in.read(header.data(), static_cast<std::streamsize>(header_len));
  if (static_cast<std::size_t>(in.gcount()) != header_len) fail(path, "truncated in the header");

  static const std::regex descr_re(R"('descr'\s*:\s*'([^']*)')");
  static const std::regex fortran_re(R"('fortran_order'\s*:\s*(True|False))");
  static const std::regex shape_re(R"('shape'\s*:\s*\(([^)]*)\))");
  std::smatch m;
  Array a;
  if (!std::regex_search(header, m, descr_re)) fail(path, "header has no 'descr': " + header);
  if (!parse_descr(m[1].str(), &a.dtype))
    fail(path, "unsupported dtype '" + m[1].str() + "' (expected uint8, <u2, <f4 or <f8)");
  if (!std::regex_search(header, m, fortran_re)) fail(path, "header has no 'fortran_order'");
  if (m[1].str() == "True")
    fail(path, "Fortran-ordered arrays are not supported (expected C order)");
  if (!std::regex_search(header, m, shape_re)) fail(path, "header has no 'shape'");
  {
    std::string dims = m[1].str();
    std::stringstream ss(dims);
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto b = item.find_first_not_of(" \t");
      if (b == std::string::npos) continue;
      const auto e = item.find_last_not_of(" \tL");
      const std::string digits = item.substr(b, e - b + 1);
      if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
        fail(path, "bad shape entry '" + digits + "' in header");
      // from_chars, not stoull: a dimension past 64 bits is a bad header, not an out_of_range.
      std::uint64_t dim = 0;
      const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), dim);
      if (ec != std::errc() || end != digits.data() + digits.size())
        fail(path, "shape entry '" + digits + "' in header does not fit in 64 bits");
      a.shape.push_back(static_cast<std::size_t>(dim));
    }
  }
  std::size_t elements = 1;
  for (std::size_t d : a.shape)
    if (__builtin_mul_overflow(elements, d, &elements) || elements > kMaxElements)
      fail(path, "shape " + shape_string(a.shape) + " has more than " +
                     std::to_string(kMaxElements) + " elements (refused before reading)");
  const std::size_t payload = elements * dtype_size(a.dtype);
  const std::streamoff data_start = in.tellg();
  const std::streamoff available = file_size - data_start;
  if (available < static_cast<std::streamoff>(payload))
    fail(path, "truncated: shape " + shape_string(a.shape) + " of " + dtype_descr(a.dtype) +
                   " needs " + std::to_string(payload) + " bytes, file has " +
                   std::to_string(available));
  if (available > static_cast<std::streamoff>(payload))
    fail(path, "size mismatch: shape " + shape_string(a.shape) + " needs " +
                   std::to_string(payload) + " bytes, file has " + std::to_string(available) +
                   " (trailing data)");
  a.bytes.resize(payload);
  in.read(reinterpret_cast<char*>(a.bytes.data()), static_cast<std::streamsize>(payload));
  if (static_cast<std::size_t>(in.gcount()) != payload) fail(path, "read error in the payload");
  return a;
}

Array read_checked(const std::string& path, DType expected_dtype,
                   const std::vector<std::size_t>& expected_shape) {
  Array a = read(path);
  if (a.dtype != expected_dtype)
    fail(path, std::string("wrong dtype: expected ") + dtype_descr(expected_dtype) + ", got " +
                   dtype_descr(a.dtype));
  bool ok = a.shape.size() == expected_shape.size();
  for (std::size_t i = 0; ok && i < expected_shape.size(); ++i)
    ok = expected_shape[i] == 0 || expected_shape[i] == a.shape[i];
  if (!ok) {
    std::string want = "(";
    for (std::size_t i = 0; i < expected_shape.size(); ++i)
      want += (i ? ", " : "") + (expected_shape[i] ? std::to_string(expected_shape[i]) : "N");
    want += ")";
    fail(path, "wrong shape: expected " + want + ", got " + shape_string(a.shape));
  }
  return a;
}

void write(const std::string& path, const Array& array) {
  const std::size_t payload = array.element_count() * dtype_size(array.dtype);
  if (array.bytes.size() != payload)
    fail(path, "cannot write: shape " + shape_string(array.shape) + " needs " +
                   std::to_string(payload) + " bytes, array holds " +
                   std::to_string(array.bytes.size()));
  std::string header = std::string("{'descr': '") + dtype_descr(array.dtype) +
                       "', 'fortran_order': False, 'shape': " + shape_string(array.shape) + ", }";
  // Pad so that magic + version + length + header + '\n' is a multiple of 64 bytes.
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  std::ofstream out(path, std::ios::binary);
  if (!out) fail(path, "cannot open for writing");
  out.write("\x93NUMPY\x01\x00", 8);
  const unsigned char len[2] = {static_cast<unsigned char>(header.size() & 0xff),
                                static_cast<unsigned char>(header.size() >> 8)};
  out.write(reinterpret_cast<const char*>(len), 2);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(reinterpret_cast<const char*>(array.bytes.data()),
            static_cast<std::streamsize>(payload));
  if (!out) fail(path, "write failed");
}

}  // namespace clearbag::npy
