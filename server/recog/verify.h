// Internal: local-feature matching with geometric verification.
#ifndef IOM_SERVER_RECOG_VERIFY_H_
#define IOM_SERVER_RECOG_VERIFY_H_

#include <vector>

#include "server/recog/key_view.h"

namespace iom::recog {

struct VerifyConfig {
  double ratio = 0.8;             // Lowe's ratio test on the 2 nearest
  double reproj_threshold = 6.0;  // pixels, homography inlier threshold
  // Random pairs of cluttered frames reach 4-9 homography inliers (4 is
  // the minimal sample); fewer than this counts as none. With fewer
  // putative matches than this the estimate is skipped: it would not count,
  // and on unrelated pairs the estimator runs all its iterations.
  int min_inliers = 10;
  // From this many putative matches a homography runs and its inliers are
  // reported as weak_inliers, below min_inliers too. At 6 (a measurement
  // option): turned COIL objects kept 5-9 consistent matches a little more
  // often than unrelated ones, too little to use in the decision
  // (docs/recognition.md), so by default no extra estimate runs.
  int min_weak_matches = 10;
  // USAC MAGSAC++ iteration cap and confidence: 2,000 samples reach 99.5%
  // confidence at a 25% inlier ratio with 4-point samples (the share a
  // turned object keeps), and bound the cost on unrelated pairs (~1 ms).
  int max_iterations = 2000;
  double confidence = 0.995;
};

struct LocalMatch {
  int matches = 0;  // putative matches passing the ratio test
  int inliers = 0;  // consistent with one homography (0 below min_inliers)
  // Consistent with one plausible homography, below min_inliers included.
  int weak_inliers = 0;
  double inlier_area = 0;  // bounding box of the inliers / query frame area
  // How much of the stored view's object the inliers span: the bounding
  // box of the stored-side inliers over the bounding box of all the stored
  // view's keypoints (its textured extent). A part many products share (a
  // keypad, a door mesh) verifies on a small share of the object.
  double coverage = 0;
  // Per query keypoint, the distance to its nearest stored descriptor
  // (empty when nothing was matched), and the query keypoints that are
  // inliers (empty below min_inliers): what the gallery-wide ratio test of
  // evidence.h needs.
  std::vector<int> nearest;
  std::vector<int> inlier_queries;
};

// Matches query descriptors against stored ones and counts the matches
// consistent with one homography (USAC MAGSAC++, deterministic). Keys of
// different local kinds give {0, 0}. Never throws.
LocalMatch VerifyLocal(const KeyView& query, const KeyView& stored,
                       const VerifyConfig& config);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_VERIFY_H_
