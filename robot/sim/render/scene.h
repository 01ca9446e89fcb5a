// The scene around the object: room background with clutter, and the
// occluder that partially hides the object in some encounters.
//
// Thread-safety: pure functions of their arguments.
#ifndef IOM_ROBOT_SIM_RENDER_SCENE_H_
#define IOM_ROBOT_SIM_RENDER_SCENE_H_

#include <opencv2/core.hpp>

#include "robot/sim/render/render.h"

namespace iom::sim {

// The canonical backdrop colour (difficulty 0).
inline const Color kBackdrop(196, 196, 196);

// What the object stands on.
enum class Support : uint8_t {
  kNone,   // hangs in the wall (a window)
  kFloor,  // stands on the floor (door, cabinet, safe)
  kTable,  // stands on a counter or table
};

// A BGR8 background of `size`: plain backdrop when view.background and
// view.clutter are zero, otherwise a wall and floor (or a counter) with
// seeded texture and view.clutter objects. base_y is the frame row where the
// object's base will be, so that it stands on the floor or counter.
cv::Mat RenderBackground(const ViewConditions& view, cv::Size size,
                         Support support, double base_y);

// Covers view.occlusion of `object_px` (the object's box in the frame) with
// an occluder entering from one side: an arm, a box or a leafy plant.
void DrawOccluder(cv::Mat& frame, const cv::Rect2d& object_px,
                  const ViewConditions& view);

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_RENDER_SCENE_H_
