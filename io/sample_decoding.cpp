// Byte-order aware sample decoding and size-checked zlib/gzip inflation.
#include "io/sample_decoding.h"

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "core/error.h"

namespace vista {

size_t sample_bytes(SampleType t) {
  switch (t) {
    case SampleType::i8:
    case SampleType::u8:
      return 1;
    case SampleType::i16:
    case SampleType::u16:
      return 2;
    case SampleType::i32:
    case SampleType::u32:
    case SampleType::f32:
      return 4;
    case SampleType::f64:
      return 8;
  }
  return 1;
}

namespace {

template <typename T>
T load(const uint8_t* p, bool swap) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap)
    for (size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(b[k], b[sizeof(T) - 1 - k]);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

}  // namespace

decltype(ScalarVolume::voxels) decode_samples(std::span<const uint8_t> bytes, SampleType type,
                                              bool big_endian, size_t count,
                                              const std::string& where) {
  const size_t size = sample_bytes(type);
  if (bytes.size() / size < count)
    throw InputError(where, "data has " + std::to_string(bytes.size()) + " bytes; " +
                                std::to_string(count) + " samples need " +
                                std::to_string(count * size));
  const bool swap = big_endian != (std::endian::native == std::endian::big);
  const uint8_t* p = bytes.data();
  auto as_float = [&](auto tag) {
    using T = decltype(tag);
    std::vector<float> v(count);
    for (size_t i = 0; i < count; ++i) {
      const double x = double(load<T>(p + i * size, swap));
      if (!std::isfinite(x))
        throw InputError(where, "sample " + std::to_string(i) + " is not a finite number");
      v[i] = float(x);
    }
    return v;
  };
  switch (type) {
    case SampleType::u8:
      return std::vector<uint8_t>(p, p + count);
    case SampleType::u16: {
      std::vector<uint16_t> v(count);
      for (size_t i = 0; i < count; ++i) v[i] = load<uint16_t>(p + 2 * i, swap);
      return v;
    }
    case SampleType::i8:
      return as_float(int8_t{});
    case SampleType::i16:
      return as_float(int16_t{});
    case SampleType::i32:
      return as_float(int32_t{});
    case SampleType::u32:
      return as_float(uint32_t{});
    case SampleType::f32:
      return as_float(float{});
    case SampleType::f64:
      return as_float(double{});
  }
  throw InputError(where, "unknown sample type");
}

std::vector<uint8_t> inflate_exact(std::span<const uint8_t> compressed, size_t expected,
                                   const std::string& where) {
  if (expected / 1032 > compressed.size() + 1024)
    throw InputError(where, std::to_string(compressed.size()) +
                                " compressed bytes cannot hold the " + std::to_string(expected) +
                                " bytes the header declares");
  std::vector<uint8_t> out(expected);
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) throw InputError(where, "zlib would not start");
  size_t in_done = 0, out_done = 0;
  int rc = Z_OK;
  // zlib counts in uInt; feed and drain in chunks so sizes over 4 GiB stay correct.
  const size_t chunk = size_t(1) << 30;
  while (rc == Z_OK) {
    z.next_in = const_cast<Bytef*>(compressed.data() + in_done);
    z.avail_in = uInt(std::min(chunk, compressed.size() - in_done));
    z.next_out = out.data() + out_done;
    z.avail_out = uInt(std::min(chunk, expected - out_done));
    const uInt in_before = z.avail_in, out_before = z.avail_out;
    rc = inflate(&z, Z_NO_FLUSH);
    in_done += in_before - z.avail_in;
    out_done += out_before - z.avail_out;
    if (rc == Z_BUF_ERROR || (rc == Z_OK && in_before == z.avail_in && out_before == z.avail_out))
      break;
    if (out_done == expected && rc == Z_OK) {
      // Full: the stream must end here, not hold more than the header says.
      uint8_t extra;
      z.next_out = &extra;
      z.avail_out = 1;
      rc = inflate(&z, Z_NO_FLUSH);
      if (rc == Z_OK && z.avail_out == 0) rc = Z_DATA_ERROR;
      break;
    }
  }
  inflateEnd(&z);
  if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT || rc == Z_MEM_ERROR)
    throw InputError(where, "compressed data is corrupt or holds more than the header declares");
  if (out_done != expected)
    throw InputError(where, "compressed data gives " + std::to_string(out_done) + " bytes; the " +
                                "header declares " + std::to_string(expected) + " (truncated?)");
  return out;
}

std::vector<uint8_t> read_whole_file(const std::filesystem::path& path, uint64_t limit) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path.string(), "cannot open");
  const auto size = uint64_t(in.tellg());
  if (size > limit)
    throw InputError(path.string(),
                     std::to_string(size >> 20) + " MiB is more than this reader allows");
  std::vector<uint8_t> bytes(size);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size));
  if (!in) throw InputError(path.string(), "read failed");
  return bytes;
}

}  // namespace vista
