#include "robot/sim/render/scratch.h"

#include <array>
#include <cstdint>
#include <vector>

namespace iom::sim {

cv::Mat Scratch(Slot slot, cv::Size size, int type) {
  thread_local std::array<std::vector<uint8_t>,
                          static_cast<size_t>(Slot::kCount)>
      buffers;
  std::vector<uint8_t>& buffer = buffers[static_cast<size_t>(slot)];
  const size_t bytes = static_cast<size_t>(size.area()) * CV_ELEM_SIZE(type);
  if (buffer.size() < bytes) buffer.resize(bytes + bytes / 2);
  return cv::Mat(size, type, buffer.data());
}

}  // namespace iom::sim
