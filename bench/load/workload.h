// What the simulated robots send: camera frames of a fixed set of objects
// (textured synthetic scenes, 640x480 JPEG by default, a few views each),
// and the recall and encounter bodies built from them. Bodies are
// assembled from pre-encoded base64 strings, so the load generator spends
// its CPU on sending, not on encoding.
#ifndef IOM_BENCH_LOAD_WORKLOAD_H_
#define IOM_BENCH_LOAD_WORKLOAD_H_

#include <string>
#include <vector>

namespace iom::load {

struct WorkloadConfig {
  int objects = 24;
  int views = 4;
  int width = 640;
  int height = 480;
  int frames = 10;  // images per encounter, first_frame included
};

class Workload {
 public:
  explicit Workload(const WorkloadConfig& config);

  int objects() const { return config_.objects; }
  size_t frame_bytes() const { return frame_bytes_; }  // mean JPEG size
  // The encounter that registers object `k` (its first view).
  std::string RegisterBody(int k) const;
  // A recall of object `k` seen in view `view`.
  std::string RecallBody(int k, int view, const std::string& robot) const;
  // An encounter with object `k`, `frames` images, a unique key.
  std::string EncounterBody(int k, int view, const std::string& key,
                            const std::string& robot) const;

 private:
  std::string Ops(int k) const;

  WorkloadConfig config_;
  std::vector<std::vector<std::string>> b64_;  // [object][view]
  size_t frame_bytes_ = 0;
};

}  // namespace iom::load

#endif  // IOM_BENCH_LOAD_WORKLOAD_H_
