#include "proto/frame.h"

namespace iom {

std::string_view QrModeName(QrMode mode) {
  switch (mode) {
    case QrMode::kNever:
      return "never";
    case QrMode::kAuto:
      return "auto";
    case QrMode::kAlways:
      return "always";
  }
  return "auto";
}

std::optional<QrMode> ParseQrMode(std::string_view name) {
  for (QrMode m : {QrMode::kNever, QrMode::kAuto, QrMode::kAlways}) {
    if (name == QrModeName(m)) return m;
  }
  return std::nullopt;
}

}  // namespace iom
