// Internal: CRC-32 (IEEE 802.3), computed by zlib's crc32.
#ifndef IOM_SERVER_RECOG_CHECKSUM_H_
#define IOM_SERVER_RECOG_CHECKSUM_H_

#include <cstdint>
#include <string_view>

namespace iom::recog {

uint32_t Crc32(std::string_view data);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_CHECKSUM_H_
