// Header-only inspection of JPEG and PNG files (no pixel decoding).
#include "server/recog/image.h"

#include <string>

namespace iom::recog {
namespace {

Status Unsupported(std::string m) {
  return Status(StatusCode::kUnsupportedMedia, std::move(m));
}
Status TooLarge(std::string m) {
  return Status(StatusCode::kPayloadTooLarge, std::move(m));
}

uint8_t Byte(std::string_view b, size_t i) {
  return static_cast<uint8_t>(b[i]);
}
uint32_t Be16(std::string_view b, size_t i) {
  return (uint32_t{Byte(b, i)} << 8) | Byte(b, i + 1);
}
uint32_t Be32(std::string_view b, size_t i) {
  return (Be16(b, i) << 16) | Be16(b, i + 2);
}

bool StartsWith(std::string_view b, std::string_view magic) {
  return b.size() >= magic.size() && b.substr(0, magic.size()) == magic;
}

constexpr std::string_view kPngMagic("\x89PNG\r\n\x1a\n", 8);

// Names formats we refuse, so the error tells the client what it sent.
std::string_view SniffOtherFormat(std::string_view b) {
  if (StartsWith(b, "GIF87a") || StartsWith(b, "GIF89a")) return "GIF";
  if (StartsWith(b, "BM")) return "BMP";
  if (b.size() >= 12 && StartsWith(b, "RIFF") && b.substr(8, 4) == "WEBP") {
    return "WebP";
  }
  if (StartsWith(b, std::string_view("II*\0", 4)) ||
      StartsWith(b, std::string_view("MM\0*", 4))) {
    return "TIFF";
  }
  return "";
}

// SOFn markers carry the frame size; C4 (DHT), C8 (JPG) and CC (DAC) share
// the range but are not frames.
bool IsStartOfFrame(uint8_t m) {
  return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
}

// Walks the marker segments up to the first scan. Entropy-coded data can
// only contain 0xFF followed by 0x00 or RSTn, so an FF D9 after SOS is the
// real end of image; a file without one was cut short.
StatusOr<ImageInfo> InspectJpeg(std::string_view b) {
  ImageInfo info{ImageFormat::kJpeg, 0, 0};
  size_t pos = 2;
  bool have_frame = false;
  while (true) {
    while (pos < b.size() && Byte(b, pos) == 0xFF && pos + 1 < b.size() &&
           Byte(b, pos + 1) == 0xFF) {
      ++pos;  // fill bytes
    }
    if (pos + 4 > b.size()) return InvalidArgument("jpeg: truncated header");
    if (Byte(b, pos) != 0xFF) return InvalidArgument("jpeg: bad marker");
    const uint8_t marker = Byte(b, pos + 1);
    if (marker == 0xD9) return InvalidArgument("jpeg: no image data");
    if ((marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {
      pos += 2;  // standalone markers carry no length
      continue;
    }
    const uint32_t len = Be16(b, pos + 2);
    if (len < 2 || pos + 2 + len > b.size()) {
      return InvalidArgument("jpeg: truncated segment");
    }
    if (IsStartOfFrame(marker)) {
      if (len < 8) return InvalidArgument("jpeg: short frame header");
      info.height = static_cast<int>(Be16(b, pos + 5));
      info.width = static_cast<int>(Be16(b, pos + 7));
      have_frame = true;
    }
    if (marker == 0xDA) break;  // start of scan: entropy data follows
    pos += 2 + len;
  }
  if (!have_frame) return InvalidArgument("jpeg: no frame header before scan");
  const std::string_view rest = b.substr(pos);
  if (rest.find("\xFF\xD9") == std::string_view::npos) {
    return InvalidArgument("jpeg: truncated (no end-of-image marker)");
  }
  return info;
}

// Walks every chunk (length, type, data, CRC) up to IEND without inflating.
StatusOr<ImageInfo> InspectPng(std::string_view b) {
  ImageInfo info{ImageFormat::kPng, 0, 0};
  size_t pos = kPngMagic.size();
  if (pos + 8 + 13 + 4 > b.size() || b.substr(pos + 4, 4) != "IHDR" ||
      Be32(b, pos) != 13) {
    return InvalidArgument("png: missing or truncated IHDR");
  }
  const uint32_t w = Be32(b, pos + 8), h = Be32(b, pos + 12);
  if (w > 0x7FFFFFFFu || h > 0x7FFFFFFFu) {
    return InvalidArgument("png: dimensions out of range");
  }
  info.width = static_cast<int>(w);
  info.height = static_cast<int>(h);
  bool have_data = false;
  while (true) {
    if (pos + 12 > b.size()) {
      return InvalidArgument("png: truncated (no IEND chunk)");
    }
    const uint64_t len = Be32(b, pos);
    const std::string_view type = b.substr(pos + 4, 4);
    if (len > 0x7FFFFFFFu || pos + 12 + len > b.size()) {
      return InvalidArgument("png: truncated chunk");
    }
    if (type == "IDAT") have_data = true;
    if (type == "IEND") break;
    pos += 12 + len;
  }
  if (!have_data) return InvalidArgument("png: no image data");
  return info;
}

Status CheckDimensions(const ImageInfo& info, const ImageLimits& limits) {
  if (info.width <= 0 || info.height <= 0) {
    return InvalidArgument("image has a zero dimension");
  }
  if (info.width > limits.max_width || info.height > limits.max_height ||
      int64_t{info.width} * info.height > limits.max_pixels) {
    return TooLarge("image " + std::to_string(info.width) + "x" +
                    std::to_string(info.height) + " exceeds the limit of " +
                    std::to_string(limits.max_width) + "x" +
                    std::to_string(limits.max_height) + ", " +
                    std::to_string(limits.max_pixels) + " pixels");
  }
  return Status::Ok();
}

}  // namespace

std::string_view ImageFormatName(ImageFormat format) {
  return format == ImageFormat::kPng ? "png" : "jpeg";
}

StatusOr<ImageInfo> InspectImage(std::string_view bytes,
                                 const ImageLimits& limits) {
  if (bytes.empty()) return InvalidArgument("empty image");
  if (bytes.size() > limits.max_bytes) {
    return TooLarge("image of " + std::to_string(bytes.size()) +
                    " bytes exceeds the limit of " +
                    std::to_string(limits.max_bytes));
  }
  const bool jpeg = StartsWith(bytes, "\xFF\xD8\xFF");
  if (!jpeg && !StartsWith(bytes, kPngMagic)) {
    const std::string_view other = SniffOtherFormat(bytes);
    return Unsupported(other.empty() ? std::string("not a JPEG or PNG image")
                                     : std::string(other) +
                                           " images are not accepted; "
                                           "send JPEG or PNG");
  }
  StatusOr<ImageInfo> info = jpeg ? InspectJpeg(bytes) : InspectPng(bytes);
  if (!info.ok()) return info;
  IOM_RETURN_IF_ERROR(CheckDimensions(*info, limits));
  return info;
}

}  // namespace iom::recog
