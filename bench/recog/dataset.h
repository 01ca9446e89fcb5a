// Benchmark data: COIL photographs and the variants generated from them.
//
// Variants model what a robot sees between encounters:
//   clean    the photograph as it is (object on black, 128×128 PNG)
//   light    brightness/contrast/gamma changed (another time of day)
//   clutter  the object cut out and pasted at a random scale and position
//            onto a procedurally generated cluttered 320×240 scene (the
//            COIL object keeps its own sharpness: enlarging a 128-pixel
//            photograph would blur it and favour the crisp clutter)
//            (shapes, textures, text), registration and query on
//            different scenes, JPEG-encoded like a camera frame
//   clutter+light  both
//   inplace  the object left where it stood: registration and query share
//            one cluttered scene (per object) with the object at the same
//            spot, and every frame is seen from a slightly shifted
//            viewpoint (small random shift, scale and roll of the whole
//            frame); unknown objects stand on scenes never registered
//   views3   clean, but 3 views per object registered, 120° apart
//   clutter+region  clutter, with the object's box given to Prepare (as a
//            robot's detector would give it)
// Everything is generated from a fixed seed.
#ifndef IOM_BENCH_RECOG_DATASET_H_
#define IOM_BENCH_RECOG_DATASET_H_

#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace iom::recog::bench {

enum class Variant {
  kClean,
  kLight,
  kClutter,
  kClutterLight,
  kInPlace,
  kViews3,
  kClutterRegion
};
const char* VariantName(Variant v);

// Loads objN__DEG.png files: objects[obj][deg] = BGR image.
struct Coil {
  std::map<int, std::map<int, cv::Mat>> objects;
};
bool LoadCoil(const std::string& dir, Coil* coil, std::string* error);

// A random cluttered scene of the given size.
cv::Mat ClutterScene(cv::Size size, uint64_t seed);

// `object` (COIL, black background) pasted onto a fresh scene of `size` at
// a random scale in [0.8, 1.3] and a random position.
// `box` (optional) gets where the object went.
cv::Mat PasteOnClutter(const cv::Mat& object, cv::Size size, uint64_t seed,
                       cv::Rect* box = nullptr);

// Random brightness, contrast and gamma change.
cv::Mat ChangeLighting(const cv::Mat& image, uint64_t seed);

// The frame the benchmark sends for (object image, variant): encoded bytes,
// PNG for clean/light (as stored), JPEG q90 for scenes, which are resized
// to `scene_size` (the latency benchmark sends 640×480).
std::string MakeFrame(const cv::Mat& object, Variant v, uint64_t seed,
                      cv::Size scene_size = cv::Size(320, 240));

// The inplace variant: `object` pasted on the scene `scene_seed` names, at
// the spot and scale that seed names, then the whole frame seen from a
// viewpoint shifted a little (`view_seed`). JPEG q90, 320×240.
std::string MakeInPlaceFrame(const cv::Mat& object, uint64_t scene_seed,
                             uint64_t view_seed);

}  // namespace iom::recog::bench

#endif  // IOM_BENCH_RECOG_DATASET_H_
