// Per-thread reusable pixel buffers for the renderer's intermediate images.
//
// A frame needs several large temporaries (the object canvas, tiles, warp
// targets). Allocating them afresh costs more than drawing into them: the
// allocator hands large blocks back to the kernel, and every new frame pays
// page faults to zero them again. Each thread therefore keeps one growing
// buffer per slot and hands out Mat headers over it.
//
// Ownership: the returned Mat does not own its pixels; it stays valid until
// the same slot is requested again on the same thread. Contents are
// unspecified. Thread-safety: buffers are thread_local, so concurrent
// renders on different threads never share one.
#ifndef IOM_ROBOT_SIM_RENDER_SCRATCH_H_
#define IOM_ROBOT_SIM_RENDER_SCRATCH_H_

#include <opencv2/core.hpp>

namespace iom::sim {

// One slot per temporary that can be alive at the same time as another.
enum class Slot {
  kCanvas,  // the object drawing
  kCanvasMask,
  kLeaf,  // a swinging leaf or drawer front, drawn before pasting
  kLeafMask,
  kTile,  // a textured fill
  kTileAlpha,
  kPaste,  // a warped leaf
  kPasteAlpha,
  kWarp,  // the warped object
  kWarpAlpha,
  kLight,  // the lighting map
  kNoise,  // a block of sensor noise
  kCount,
};

cv::Mat Scratch(Slot slot, cv::Size size, int type);

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_RENDER_SCRATCH_H_
