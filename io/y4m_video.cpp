// YUV4MPEG2 writing and reading: a text header of space-separated tagged fields, then for each
// frame a "FRAME" line and the Y, Cb and Cr planes.
#include "io/y4m_video.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>

#include "core/error.h"

namespace vista {
namespace {

uint8_t clamp_byte(double v) {
  return uint8_t(std::clamp(std::lround(v), 0L, 255L));
}

bool parse_int(std::string_view s, int* out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

void rgb_to_ycbcr(const uint8_t* p, uint8_t* y, uint8_t* cb, uint8_t* cr) {
  const double r = p[0], g = p[1], b = p[2];
  *y = clamp_byte(16.0 + 0.256788 * r + 0.504129 * g + 0.097906 * b);
  *cb = clamp_byte(128.0 - 0.148223 * r - 0.290993 * g + 0.439216 * b);
  *cr = clamp_byte(128.0 + 0.439216 * r - 0.367788 * g - 0.071427 * b);
}

void ycbcr_to_rgb(uint8_t y, uint8_t cb, uint8_t cr, uint8_t* rgb) {
  const double l = 1.164383 * (y - 16.0), u = cb - 128.0, v = cr - 128.0;
  rgb[0] = clamp_byte(l + 1.596027 * v);
  rgb[1] = clamp_byte(l - 0.391762 * u - 0.812968 * v);
  rgb[2] = clamp_byte(l + 2.017232 * u);
}

Y4mWriter::Y4mWriter(const std::filesystem::path& path, int width, int height, int fps_num,
                     int fps_den)
    : path_(path), width_(width), height_(height) {
  if (width <= 0 || height <= 0 || fps_num <= 0 || fps_den <= 0)
    throw InputError(path.string(), "y4m: size and frame rate must be positive");
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw InputError(path.string(), "cannot create the video file");
  if (std::fprintf(file_, "YUV4MPEG2 W%d H%d F%d:%d Ip A1:1 C444\n", width, height, fps_num,
                   fps_den) < 0)
    throw InputError(path.string(), "cannot write the video header");
  planes_.resize(size_t(width) * size_t(height) * 3);
}

Y4mWriter::~Y4mWriter() {
  if (file_) std::fclose(file_);
}

void Y4mWriter::write(const RgbImage& image) {
  if (image.width != width_ || image.height != height_)
    throw InputError(path_.string(), "y4m: frame size differs from the video's");
  const size_t n = size_t(width_) * size_t(height_);
  for (size_t i = 0; i < n; ++i)
    rgb_to_ycbcr(&image.rgb[i * 3], &planes_[i], &planes_[n + i], &planes_[2 * n + i]);
  if (std::fputs("FRAME\n", file_) < 0 || std::fwrite(planes_.data(), 1, 3 * n, file_) != 3 * n ||
      std::fflush(file_) != 0)
    throw InputError(path_.string(),
                     "cannot write frame " + std::to_string(frames_) + " (disk full?)");
  ++frames_;
}

Y4mVideo parse_y4m(std::span<const uint8_t> bytes, const std::string& where) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  auto fail = [&](size_t at, const std::string& what) -> Y4mVideo {
    throw InputError(where, "byte " + std::to_string(at) + ": " + what);
  };
  constexpr std::string_view kMagic = "YUV4MPEG2";
  if (text.substr(0, kMagic.size()) != kMagic) return fail(0, "not a YUV4MPEG2 file");
  const size_t eol = text.find('\n');
  if (eol == std::string_view::npos || eol > 4096) return fail(0, "header line not terminated");
  Y4mVideo v;
  size_t pos = kMagic.size();
  while (pos < eol) {
    if (text[pos] == ' ') {
      ++pos;
      continue;
    }
    const size_t end = std::min(text.find(' ', pos), eol);
    const std::string_view field = text.substr(pos, end - pos);
    const char tag = field[0];
    const std::string_view value = field.substr(1);
    if (tag == 'W' && !parse_int(value, &v.width)) return fail(pos, "bad width");
    if (tag == 'H' && !parse_int(value, &v.height)) return fail(pos, "bad height");
    if (tag == 'F') {
      const size_t colon = value.find(':');
      if (colon == std::string_view::npos || !parse_int(value.substr(0, colon), &v.fps_num) ||
          !parse_int(value.substr(colon + 1), &v.fps_den) || v.fps_num <= 0 || v.fps_den <= 0)
        return fail(pos, "bad frame rate");
    }
    if (tag == 'I' && value != "p" && value != "?") return fail(pos, "interlaced video");
    if (tag == 'C') v.chroma = std::string(value);
    pos = end;
  }
  if (v.width <= 0 || v.height <= 0 || v.width > 16384 || v.height > 16384)
    return fail(0, "width and height must lie in [1, 16384]");
  const bool c444 = v.chroma == "444";
  if (!c444 && v.chroma.rfind("420", 0) != 0)
    return fail(0, "chroma " + v.chroma + " is not read (4:4:4 and 4:2:0 are)");
  const size_t n = size_t(v.width) * size_t(v.height);
  const size_t cw = c444 ? size_t(v.width) : size_t(v.width + 1) / 2;
  const size_t ch = c444 ? size_t(v.height) : size_t(v.height + 1) / 2;
  const size_t frame_bytes = n + 2 * cw * ch;
  pos = eol + 1;
  while (pos < text.size()) {
    if (text.substr(pos, 5) != "FRAME") return fail(pos, "expected FRAME");
    const size_t fe = text.find('\n', pos);
    if (fe == std::string_view::npos || fe - pos > 4096)
      return fail(pos, "FRAME line not terminated");
    pos = fe + 1;
    if (text.size() - pos < frame_bytes)
      return fail(pos, "frame " + std::to_string(v.frames.size()) + " is truncated");
    const uint8_t* y = bytes.data() + pos;
    const uint8_t* cb = y + n;
    const uint8_t* cr = cb + cw * ch;
    RgbImage img(v.width, v.height);
    for (int j = 0; j < v.height; ++j)
      for (int i = 0; i < v.width; ++i) {
        const size_t c = c444 ? size_t(j) * cw + size_t(i) : size_t(j / 2) * cw + size_t(i / 2);
        ycbcr_to_rgb(y[size_t(j) * size_t(v.width) + size_t(i)], cb[c], cr[c], img.at(i, j));
      }
    v.frames.push_back(std::move(img));
    pos += frame_bytes;
  }
  return v;
}

Y4mVideo read_y4m(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot open the video file");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  return parse_y4m(bytes, path.string());
}

}  // namespace vista
