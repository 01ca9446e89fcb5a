// Rendering of simulated camera frames: one object instance (appearance.h)
// in one encounter's view conditions and articulated state.
//
// A frame is built as a robot camera would see it: a room background with
// seeded clutter, the object placed and seen from the encounter's viewpoint
// (a perspective warp of the drawn object), an optional occluder in front,
// then lighting, optics and sensor effects. Everything is a pure function of
// its inputs: the same (Appearance, ViewConditions, RenderState, size) gives
// a bit-identical image.
//
// Cost: a 640x480 frame takes a few milliseconds of one core (see
// `iom-sim-render --bench`); per-thread scratch buffers (scratch.h) are kept
// between calls, and the first noisy frame in a process builds a shared
// 4 MB sensor-noise field once.
//
// Thread-safety: all functions are reentrant and may run concurrently.
#ifndef IOM_ROBOT_SIM_RENDER_RENDER_H_
#define IOM_ROBOT_SIM_RENDER_RENDER_H_

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>

#include "proto/status.h"
#include "robot/sim/render/appearance.h"

namespace iom::sim {

// What the object's articulated parts look like at one moment of an
// encounter, so the simulator can emit a frame after each operation. Fields
// a task has no part for are ignored:
//
//   task             open          turn          lift     released
//   microwave        door          timer knob    -        release button
//   door             leaf          handle        -        lock
//   bottle           -             cap           cap      -
//   cabinet          top drawer    -             -        lock
//   pen              -             cap           cap      -
//   pressure-cooker  -             lid           lid      valve
//   coffee-machine   top lid       knob          -        -
//   window           sash          handle        -        -
//   lamp             -             switch knob   -        -
//   safe             door          dial          -        handle
//   (other tasks)    front panel   handle        -        -
//
// light_on lights a lamp, a coffee machine's power light and display, or a
// microwave's cavity. Parts a particular model lacks (a microwave with a
// keypad has no timer knob; a keypad safe has no dial and shows `released`
// on its display) leave the field without effect. Handles travel about an
// eighth of a turn (turn = +/-0.125); caps and lids carry ridges, marks or a
// clip that travel round with the turn; a bottle cap turned but not lifted
// sits a hairline higher, as an unscrewed cap does.
struct RenderState {
  double open = 0.0;  // 0 closed .. 1 fully open
  double turn = 0.0;  // in turns, positive clockwise as seen from the front
  double lift = 0.0;  // 0 seated .. 1 lifted clear
  bool released = false;
  bool light_on = false;
};

// One encounter's viewing conditions. All-default values are the canonical
// view: frontal, centred, even neutral light, no noise, a plain backdrop.
struct ViewConditions {
  uint64_t seed = 0;  // places clutter, shadow, occluder and noise

  // Geometry.
  double yaw_deg = 0.0;    // turn about the vertical axis (positive: right)
  double pitch_deg = 0.0;  // tilt about the horizontal axis (positive: down)
  double roll_deg = 0.0;   // in-plane rotation
  double scale = 0.68;     // body extent as a fraction of the frame, along
                           // whichever axis binds first
  double offset_x = 0.0;   // body centre offset, fraction of frame width
  double offset_y = 0.0;   // ... and of frame height

  // Lighting: out = in * gain * ramp * shadow * temperature + bias.
  double gain = 1.0;
  double bias = 0.0;        // grey levels
  double color_temp = 0.0;  // -1 warm (tungsten) .. +1 cool (overcast)
  double gradient = 0.0;    // brightness ramp, +/- this fraction at the edges
  double gradient_angle_deg = 0.0;
  double shadow = 0.0;  // depth of a soft cast shadow, 0 none .. 1 black

  // Optics and sensor.
  double blur_sigma = 0.0;   // pixels
  double noise_sigma = 0.0;  // Gaussian noise, grey levels
  // The quality to send this frame at: Render does not compress, the
  // caller passes this to EncodeJpeg (which adds the artefacts).
  int jpeg_quality = 95;

  // Scene.
  double background = 0.0;  // 0 plain backdrop .. 1 a fully varied room
  int clutter = 0;          // objects scattered around the scene
  double occlusion = 0.0;   // fraction of the object's box an occluder covers
};

// How far each condition may stray from canonical at difficulty 1; a
// difficulty d scales every range by d.
struct ViewRanges {
  double yaw_deg = 35.0;
  double pitch_deg = 20.0;
  double roll_deg = 10.0;
  double scale_spread = 0.15;  // scale in 0.68 +/- this
  double offset = 0.1;
  double gain = 0.35;
  double bias = 25.0;
  double color_temp = 0.6;
  double gradient = 0.35;
  double shadow = 0.5;
  double blur_sigma = 1.5;
  double noise_sigma = 7.0;
  int jpeg_quality_min = 40;  // quality in 95 .. this
  int clutter_max = 12;
  double occlusion_max = 0.3;
};

// Random conditions for one encounter. difficulty is clamped to [0, 1];
// 0 gives the canonical view whatever the seed.
ViewConditions RandomView(uint64_t seed, double difficulty,
                          const ViewRanges& ranges = {});

// The frame (BGR8, `size`) of `appearance` seen under `view` in `state`.
// Bit-identical for identical inputs with the same build and OpenCV. Out of
// range view values are clamped (angles to +/-60 degrees, occlusion to 0.9,
// clutter to 200, ...), as are open and lift (to [0, 1]); each side of
// `size` is clamped to [16, 8192].
cv::Mat Render(const Appearance& appearance, const ViewConditions& view,
               const RenderState& state, cv::Size size = {640, 480});

// JPEG bytes of a BGR8 image; empty if the image cannot be encoded.
std::string EncodeJpeg(const cv::Mat& image, int quality = 90);
// Decodes JPEG or PNG bytes into BGR8.
StatusOr<cv::Mat> DecodeImage(std::string_view bytes);

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_RENDER_RENDER_H_
