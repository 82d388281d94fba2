// libspng encode/decode of 8-bit RGB images.
#include "io/png_file.h"

#include <spng.h>

#include <cstdio>
#include <memory>

#include "core/error.h"

namespace vista {
namespace {

struct CtxDeleter {
  void operator()(spng_ctx* c) const { spng_ctx_free(c); }
};
struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};

void check(int rc, const std::filesystem::path& path, const char* what) {
  if (rc != 0) throw InputError(path.string(), std::string(what) + ": " + spng_strerror(rc));
}

}  // namespace

void write_png(const std::filesystem::path& path, const RgbImage& image,
               PngCompression compression) {
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "wb"));
  if (!f) throw InputError(path.string(), "cannot open for writing");
  std::unique_ptr<spng_ctx, CtxDeleter> ctx(spng_ctx_new(SPNG_CTX_ENCODER));
  check(spng_set_png_file(ctx.get(), f.get()), path, "set file");
  if (compression == PngCompression::fast) {
    check(spng_set_option(ctx.get(), SPNG_IMG_COMPRESSION_LEVEL, 1), path, "compression level");
    check(spng_set_option(ctx.get(), SPNG_FILTER_CHOICE, SPNG_FILTER_CHOICE_SUB), path, "filter");
  }
  spng_ihdr ihdr{};
  ihdr.width = uint32_t(image.width);
  ihdr.height = uint32_t(image.height);
  ihdr.bit_depth = 8;
  ihdr.color_type = SPNG_COLOR_TYPE_TRUECOLOR;
  check(spng_set_ihdr(ctx.get(), &ihdr), path, "header");
  check(spng_encode_image(ctx.get(), image.rgb.data(), image.rgb.size(), SPNG_FMT_PNG,
                          SPNG_ENCODE_FINALIZE),
        path, "encode");
  ctx.reset();
  // Buffered bytes reach the disk only here: a full disk shows as a failed flush or close.
  const bool flushed = std::fflush(f.get()) == 0 && !std::ferror(f.get());
  if (std::fclose(f.release()) != 0 || !flushed)
    throw InputError(path.string(), "write failed (disk full or the device refused it)");
}

RgbImage read_png(const std::filesystem::path& path) {
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw InputError(path.string(), "cannot open for reading");
  std::unique_ptr<spng_ctx, CtxDeleter> ctx(spng_ctx_new(0));
  check(spng_set_png_file(ctx.get(), f.get()), path, "set file");
  spng_ihdr ihdr{};
  check(spng_get_ihdr(ctx.get(), &ihdr), path, "header");
  size_t size = 0;
  check(spng_decoded_image_size(ctx.get(), SPNG_FMT_RGB8, &size), path, "size");
  RgbImage img(int(ihdr.width), int(ihdr.height));
  if (size != img.rgb.size()) throw InputError(path.string(), "unexpected decoded size");
  check(spng_decode_image(ctx.get(), img.rgb.data(), size, SPNG_FMT_RGB8, 0), path, "decode");
  return img;
}

}  // namespace vista
