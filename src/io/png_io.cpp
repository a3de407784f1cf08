// PNG through libpng. libpng reports errors by longjmp: each function that calls setjmp does
// nothing else but call a helper, so no C++ object with a destructor lives in a frame that a
// longjmp skips, and no local is read after one (no -Wclobbered hazards).
#include <png.h>

#include <cstdio>
#include <cstring>
#include <new>

#include "image_codecs.h"

namespace splatrig::io::detail {

namespace {

// Where libpng's error callback leaves its message, and what the reader saw.
struct PngContext {
  char message[256] = "unknown libpng error";
  const std::byte* data = nullptr;  // reading: the whole file
  std::size_t size = 0;
  std::size_t pos = 0;
  bool truncated = false;
  bool too_large = false;
};

void on_png_error(png_structp png, png_const_charp message) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  std::snprintf(ctx->message, sizeof ctx->message, "%s", message);
  png_longjmp(png, 1);
}

// Warnings are about ancillary chunks (colour profiles, text) that we do not use.
void on_png_warning(png_structp, png_const_charp) {}

void read_from_memory(png_structp png, png_bytep out, png_size_t n) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  if (n > ctx->size - ctx->pos) {
    ctx->truncated = true;
    png_error(png, "truncated");
  }
  std::memcpy(out, ctx->data + ctx->pos, n);
  ctx->pos += n;
}

void read_all(png_structp png, png_infop info, PngContext* ctx, Image* out) {
  png_set_read_fn(png, ctx, read_from_memory);
  // libpng's own limit (1e6 per side) stays as a backstop; ours is checked after png_read_info,
  // which allocates nothing sized by the header (ancillary chunks are capped by libpng).
  png_read_info(png, info);
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0;
  png_get_IHDR(png, info, &width, &height, &bit_depth, &color_type, nullptr, nullptr, nullptr);
  if (!decoded_size_allowed(width, height)) {
    ctx->too_large = true;
    std::snprintf(ctx->message, sizeof ctx->message, "%s",
                  too_large_message("PNG", width, height).c_str());
    png_longjmp(png, 1);
  }
  // To 8-bit RGB whatever the file holds.
  png_set_expand(png);    // palette → RGB, grey < 8 bits → 8, tRNS → alpha
  png_set_scale_16(png);  // rounds, where strip_16 would truncate
  png_set_strip_alpha(png);
  if (!(color_type & PNG_COLOR_MASK_COLOR)) png_set_gray_to_rgb(png);
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != static_cast<std::size_t>(width) * 3)
    png_error(png, "unexpected row size after conversion to RGB");
  out->width = static_cast<int>(width);
  out->height = static_cast<int>(height);
  out->channels = 3;
  out->pixels.assign(static_cast<std::size_t>(width) * height * 3, 0);
  for (int pass = 0; pass < passes; ++pass)
    for (int y = 0; y < out->height; ++y) png_read_row(png, out->row(y), nullptr);
  png_read_end(png, nullptr);  // reads through IEND, so a cut-off tail is noticed
}

bool guarded_read(png_structp png, png_infop info, PngContext* ctx, Image* out) {
  if (setjmp(png_jmpbuf(png))) return false;
  read_all(png, info, ctx, out);
  return true;
}

void write_all(png_structp png, png_infop info, const Image& image, std::FILE* file) {
  png_init_io(png, file);
  const int color_type = image.channels == 1   ? PNG_COLOR_TYPE_GRAY
                         : image.channels == 3 ? PNG_COLOR_TYPE_RGB
                                               : PNG_COLOR_TYPE_RGB_ALPHA;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 1);  // zlib's fastest: pictures, written often, read rarely
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y) png_write_row(png, image.row(y));
  png_write_end(png, nullptr);
}

bool guarded_write(png_structp png, png_infop info, const Image& image, std::FILE* file) {
  if (setjmp(png_jmpbuf(png))) return false;
  write_all(png, info, image, file);
  return true;
}

// The size from IHDR, which must come first (signature 8 bytes, then length 13, "IHDR", width,
// height, big-endian), read before libpng sees the file: libpng only hands it over after reading
// on to the first IDAT.
bool peek_ihdr_size(std::span<const std::byte> bytes, std::uint32_t* width, std::uint32_t* height) {
  if (bytes.size() < 24 || std::memcmp(bytes.data() + 12, "IHDR", 4) != 0) return false;
  auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = v << 8 | std::to_integer<std::uint32_t>(bytes[at + i]);
    return v;
  };
  *width = be32(16);
  *height = be32(20);
  return true;
}

}  // namespace

Result<Image> decode_png(std::span<const std::byte> bytes, const std::string& name) {
  std::uint32_t width = 0, height = 0;
  if (peek_ihdr_size(bytes, &width, &height) && !decoded_size_allowed(width, height))
    return format_error(too_large_message("PNG", width, height)).with_file(name);
  PngContext ctx;
  ctx.data = bytes.data();
  ctx.size = bytes.size();
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return format_error("cannot initialise libpng").with_file(name);
  }
  Image image;
  bool ok = false;
  try {
    ok = guarded_read(png, info, &ctx, &image);
  } catch (const std::bad_alloc&) {
    std::snprintf(ctx.message, sizeof ctx.message, "out of memory");
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (ok) return image;
  if (ctx.truncated)
    return format_error("truncated PNG (the file ends inside a chunk)")
        .with_file(name)
        .at_byte(ctx.size);
  return format_error(ctx.too_large ? std::string(ctx.message)
                                    : std::string("bad PNG: ") + ctx.message)
      .with_file(name);
}

Status encode_png(const Image& image, std::FILE* out) {
  PngContext ctx;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return write_error("cannot initialise libpng");
  }
  const bool ok = guarded_write(png, info, image, out);
  png_destroy_write_struct(&png, &info);
  if (ok) return Status::ok();
  return write_error(std::string("PNG encoding failed: ") + ctx.message);
}

}  // namespace splatrig::io::detail
