// Internal: a second appearance cue beside the colour histogram, the
// object's edge orientations.
//
// Colour alone cannot tell apart objects of the same colours (on COIL a red
// tomato and a red fire truck reach colour similarity 0.78); their outlines
// and inner edges differ. The cue is a histogram of gradient orientations
// (unsigned, kShapeOrientations bins, soft-assigned), weighted by gradient
// magnitude and the same centred Gaussian the colour descriptor uses, in
// two rings around the image centre (inner: the object's face, outer: its
// outline). Normalised, it does not change with brightness or contrast;
// a turntable turn changes the object's aspect but much less which
// directions its edges run in. In-plane rotation of the camera does change
// it (robot cameras are mostly upright).
//
// Stored quantised (one byte per bin of the unit-length histogram, scaled
// by 255): kShapeCueBytes bytes per view; the similarity is the cosine.
//
// Measured, not shipped (docs/recognition.md, "a second appearance cue"):
// Prepare computes it only with RecognizerConfig::shape_cue.
//
// Thread-safety: free functions, no shared state.
#ifndef IOM_SERVER_RECOG_SHAPE_CUE_H_
#define IOM_SERVER_RECOG_SHAPE_CUE_H_

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace iom::recog {

inline constexpr int kShapeOrientations = 12;
inline constexpr int kShapeRings = 2;
inline constexpr int kShapeCueBytes = kShapeOrientations * kShapeRings;

// The cue of a BGR working image; with a mask (CV_8U, the image's size),
// pixels count in proportion to it. Empty when the image has no edges
// (a flat frame): no evidence. Throws cv::Exception (callers catch).
std::vector<uint8_t> ShapeCue(const cv::Mat& bgr,
                              const cv::Mat& mask = cv::Mat());

// Similarity of two cues in [0, 1]; 0 when either is empty or they differ
// in size (a view stored before the cue existed gives no evidence).
double ShapeSimilarity(const std::vector<uint8_t>& a,
                       const std::vector<uint8_t>& b);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_SHAPE_CUE_H_
