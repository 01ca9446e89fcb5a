// Internal: finding and reading QR codes in a decoded frame.
//
// QR codes are an explicit key: a robot operator may tag objects.
#ifndef IOM_SERVER_RECOG_QR_H_
#define IOM_SERVER_RECOG_QR_H_

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace iom::recog {

// The payload of a readable QR code in the BGR frame, or nullopt. Catches
// cv::Exception (a detector failure means no readable code).
std::optional<std::string> FindQr(const cv::Mat& bgr);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_QR_H_
