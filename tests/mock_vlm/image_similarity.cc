#include "tests/mock_vlm/image_similarity.h"

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>

// jpeglib.h needs FILE and size_t declared first.
#include <jpeglib.h>
#include <png.h>

namespace iom::mock {
namespace {

constexpr int kMaxSide = 8192;
constexpr int kThumb = 16;

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
};

[[noreturn]] void OnJpegError(j_common_ptr cinfo) {
  std::longjmp(reinterpret_cast<JpegError*>(cinfo->err)->jump, 1);
}
void OnJpegMessage(j_common_ptr) {}  // corrupt input is expected: stay quiet

// Kept free of C++ objects with destructors: longjmp must not skip any.
bool DecodeJpegInto(const unsigned char* data, size_t size, RgbImage* out) {
  jpeg_decompress_struct cinfo;
  JpegError error;
  cinfo.err = jpeg_std_error(&error.mgr);
  error.mgr.error_exit = OnJpegError;
  error.mgr.output_message = OnJpegMessage;
  if (setjmp(error.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, data, static_cast<unsigned long>(size));
  jpeg_read_header(&cinfo, TRUE);
  cinfo.out_color_space = JCS_RGB;
  if (cinfo.image_width > kMaxSide || cinfo.image_height > kMaxSide) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  jpeg_start_decompress(&cinfo);
  out->width = static_cast<int>(cinfo.output_width);
  out->height = static_cast<int>(cinfo.output_height);
  out->pixels.resize(static_cast<size_t>(out->width) * out->height * 3);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = out->pixels.data() +
                   static_cast<size_t>(cinfo.output_scanline) * out->width * 3;
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return true;
}

std::optional<RgbImage> DecodePng(std::string_view encoded) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, encoded.data(),
                                        encoded.size())) {
    return std::nullopt;
  }
  if (image.width > kMaxSide || image.height > kMaxSide) {
    png_image_free(&image);
    return std::nullopt;
  }
  image.format = PNG_FORMAT_RGB;
  RgbImage out;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.pixels.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.pixels.data(), 0, nullptr)) {
    png_image_free(&image);
    return std::nullopt;
  }
  return out;
}

}  // namespace

std::optional<RgbImage> DecodeImage(std::string_view encoded) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(encoded.data());
  if (encoded.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8) {
    RgbImage out;
    if (!DecodeJpegInto(bytes, encoded.size(), &out)) return std::nullopt;
    return out;
  }
  if (encoded.size() >= 8 && bytes[0] == 0x89 &&
      encoded.substr(1, 3) == "PNG") {
    return DecodePng(encoded);
  }
  return std::nullopt;
}

std::vector<unsigned char> Thumbnail(const RgbImage& image) {
  std::vector<unsigned char> thumb(kThumb * kThumb * 3, 0);
  if (image.width <= 0 || image.height <= 0) return thumb;
  for (int ty = 0; ty < kThumb; ++ty) {
    const int y0 = ty * image.height / kThumb;
    const int y1 = std::max(y0 + 1, (ty + 1) * image.height / kThumb);
    for (int tx = 0; tx < kThumb; ++tx) {
      const int x0 = tx * image.width / kThumb;
      const int x1 = std::max(x0 + 1, (tx + 1) * image.width / kThumb);
      long sum[3] = {0, 0, 0};
      for (int y = y0; y < y1; ++y) {
        const unsigned char* row =
            &image.pixels[(static_cast<size_t>(y) * image.width) * 3];
        for (int x = x0; x < x1; ++x) {
          for (int c = 0; c < 3; ++c) sum[c] += row[x * 3 + c];
        }
      }
      const long n = static_cast<long>(y1 - y0) * (x1 - x0);
      for (int c = 0; c < 3; ++c) {
        thumb[(ty * kThumb + tx) * 3 + c] =
            static_cast<unsigned char>(sum[c] / n);
      }
    }
  }
  return thumb;
}

double ThumbnailDistance(const std::vector<unsigned char>& a,
                         const std::vector<unsigned char>& b) {
  if (a.size() != b.size() || a.empty()) return 255.0;
  long total = 0;
  for (size_t i = 0; i < a.size(); ++i) total += std::abs(a[i] - b[i]);
  return static_cast<double>(total) / static_cast<double>(a.size());
}

}  // namespace iom::mock
