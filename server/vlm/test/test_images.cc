#include "server/vlm/test/test_images.h"

#include <jpeglib.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

namespace iom::vlm::testing {

std::string ColourJpeg(int r, int g, int b) {
  constexpr int kW = 64, kH = 48;
  std::vector<unsigned char> rgb(kW * kH * 3);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool stripe = std::abs(x * kH / kW - y) <= 2;
      unsigned char* p = &rgb[(y * kW + x) * 3];
      p[0] = static_cast<unsigned char>(stripe ? r / 2 : r);
      p[1] = static_cast<unsigned char>(stripe ? g / 2 : g);
      p[2] = static_cast<unsigned char>(stripe ? b / 2 : b);
    }
  }
  jpeg_compress_struct cinfo;
  jpeg_error_mgr error;
  cinfo.err = jpeg_std_error(&error);  // aborts on error: fine in a test
  jpeg_create_compress(&cinfo);
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&cinfo, &buffer, &size);
  cinfo.image_width = kW;
  cinfo.image_height = kH;
  cinfo.input_components = 3;
  cinfo.in_color_space = JCS_RGB;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, 90, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = &rgb[cinfo.next_scanline * kW * 3];
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  std::string out(reinterpret_cast<char*>(buffer), size);
  std::free(buffer);
  return out;
}

}  // namespace iom::vlm::testing
