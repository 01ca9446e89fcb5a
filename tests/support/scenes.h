// Synthetic camera frames for tests: a textured scene unique to a seed, seen
// with a small shift and exposure change per view (enough structure for the
// recognizer's local features), encoded as JPEG.
#ifndef IOM_TESTS_SUPPORT_SCENES_H_
#define IOM_TESTS_SUPPORT_SCENES_H_

#include <string>

namespace iom::testing {

std::string SceneJpeg(int seed, int view, int width = 640, int height = 480);

}  // namespace iom::testing

#endif  // IOM_TESTS_SUPPORT_SCENES_H_
