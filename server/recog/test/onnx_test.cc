// The optional ONNX embedder, with a tiny model written by the test itself
// (no model can be downloaded here): GlobalAveragePool over the input, so
// the embedding is the normalised mean colour.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "server/recog/recognizer.h"
#include "server/recog/test/test_images.h"

namespace iom::recog {
namespace {

// Minimal protobuf writer for the few ONNX messages needed.
std::string Varint(uint64_t v) {
  std::string out;
  do {
    uint8_t b = v & 0x7F;
    v >>= 7;
    if (v) b |= 0x80;
    out += static_cast<char>(b);
  } while (v);
  return out;
}
std::string Field(int number, const std::string& payload) {  // wire type 2
  return Varint((number << 3) | 2) + Varint(payload.size()) + payload;
}
std::string IntField(int number, uint64_t v) {  // wire type 0
  return Varint(number << 3) + Varint(v);
}

// ValueInfoProto: a float tensor of the given shape.
std::string TensorInfo(const std::string& name, std::vector<int> dims) {
  std::string shape;
  for (int d : dims) shape += Field(1, IntField(1, d));
  const std::string tensor = IntField(1, 1) + Field(2, shape);
  return Field(1, name) + Field(2, Field(1, tensor));
}

std::string GapModel() {
  const std::string node =
      Field(1, "x") + Field(2, "y") + Field(4, "GlobalAveragePool");
  const std::string graph = Field(1, node) + Field(2, "gap") +
                            Field(11, TensorInfo("x", {1, 3, 224, 224})) +
                            Field(12, TensorInfo("y", {1, 3, 1, 1}));
  return IntField(1, 7) + Field(7, graph) + Field(8, IntField(2, 13));
}

TEST(OnnxEmbedderTest, LoadsAModelAndEmbedsKeys) {
  const std::string path = ::testing::TempDir() + "/gap.onnx";
  std::ofstream(path, std::ios::binary) << GapModel();
  RecognizerConfig config;
  config.onnx_model_path = path;
  auto created = Recognizer::Create(config);
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  auto rec = std::move(created).value();
  auto p = rec->Prepare(testing::CoilBytes("obj5__0"));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  ASSERT_EQ(p->key.embedding.size(), 3u);
  EXPECT_EQ(p->key.embedder_id.rfind("onnx-", 0), 0u);
  double norm = 0;
  for (float v : p->key.embedding) norm += v * v;
  EXPECT_NEAR(norm, 1.0, 1e-4);
  ASSERT_TRUE(rec->AddView(5, 1, p->key).ok());
  const Recognition r =
      rec->Recognize(rec->Prepare(testing::CoilBytes("obj5__10"))->key);
  EXPECT_TRUE(r.hit) << r.reason;
  // A key made without the model cannot join this store.
  auto plain = std::move(Recognizer::Create({})).value();
  const KeyView builtin = plain->Prepare(testing::CoilBytes("obj1__0"))->key;
  EXPECT_EQ(rec->AddView(1, 2, builtin).code(),
            StatusCode::kFailedPrecondition);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace iom::recog
