// Installs the client (cmake --install --component iom_client) to a
// temporary prefix, checks the public headers stand alone, builds
// test/consumer against the prefix with find_package(iom), and runs the
// consumer against a real iomd: what a robot project outside this tree does.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "client/test/iomd_process.h"

namespace iom::client {
namespace {

namespace fs = std::filesystem;
using testing::ProcessResult;
using testing::RunProcess;

class InstallTest : public ::testing::Test {
 protected:
  void SetUp() override { root_ = testing::MakeTempDir(); }
  void TearDown() override { fs::remove_all(root_); }
  std::string root_;
};

// Every #include of an installed header is a standard header or another
// iom/ header: nothing of httplib, nlohmann, proto/ or server/.
void ExpectSelfContained(const fs::path& include_dir) {
  static const std::regex kInclude(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  int headers = 0;
  for (const auto& entry : fs::directory_iterator(include_dir / "iom")) {
    ++headers;
    std::ifstream in(entry.path());
    std::string line;
    while (std::getline(in, line)) {
      std::smatch m;
      if (!std::regex_search(line, m, kInclude)) continue;
      const std::string target = m[2].str();
      const bool ok = m[1].str() == "<" ? target.find('.') == std::string::npos
                                        : target.rfind("iom/", 0) == 0;
      EXPECT_TRUE(ok) << entry.path() << " includes " << target;
    }
  }
  EXPECT_GE(headers, 3);
}

TEST_F(InstallTest, FindPackageConsumerBuildsAndTalksToTheDaemon) {
  const std::string prefix = root_ + "/prefix";
  ProcessResult install =
      RunProcess({IOM_CMAKE_COMMAND, "--install", IOM_BUILD_DIR, "--prefix",
                  prefix, "--component", "iom_client"},
                 {});
  ASSERT_EQ(install.exit_code, 0) << install.out << install.err;
  ASSERT_TRUE(fs::exists(prefix + "/include/iom/client.h"));
  ExpectSelfContained(prefix + "/include");

  const std::string build = root_ + "/consumer-build";
  ProcessResult configure = RunProcess(
      {IOM_CMAKE_COMMAND, "-S", IOM_CONSUMER_DIR, "-B", build,
       "-DCMAKE_PREFIX_PATH=" + prefix, "-DCMAKE_BUILD_TYPE=Release",
       std::string("-DCMAKE_CXX_COMPILER=") + IOM_CXX_COMPILER,
       std::string("-DCMAKE_CXX_FLAGS=") + IOM_CONSUMER_FLAGS,
       std::string("-DCMAKE_EXE_LINKER_FLAGS=") + IOM_CONSUMER_FLAGS},
      {});
  ASSERT_EQ(configure.exit_code, 0) << configure.out << configure.err;
  ProcessResult compile = RunProcess({IOM_CMAKE_COMMAND, "--build", build}, {});
  ASSERT_EQ(compile.exit_code, 0) << compile.out << compile.err;

  std::string error;
  auto daemon = testing::IomdProcess::Start({}, &error);
  ASSERT_TRUE(daemon) << error;
  ProcessResult run = RunProcess({build + "/iom_consumer", daemon->url()}, {});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out.rfind("consumer ok ", 0), 0u) << run.out;
}

}  // namespace
}  // namespace iom::client
