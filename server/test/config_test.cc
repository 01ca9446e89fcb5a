// iomd's configuration precedence, as docs/operations.md promises it:
// command-line flags > IOM_* environment variables > config file >
// defaults, one test per pair, on the real parser with a real file and real
// environment variables.
#include "server/config.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace iom::daemon {
namespace {

class ConfigPrecedenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/iom-config-test-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    for (const char* name : kVariables) ::unsetenv(name);
  }
  void TearDown() override {
    for (const char* name : kVariables) ::unsetenv(name);
    std::filesystem::remove_all(dir_);
  }

  std::string WriteConfig(const std::string& text) {
    const std::string path = dir_ + "/iomd.toml";
    std::ofstream(path) << text;
    return path;
  }

  static ParsedCommandLine Parse(std::vector<std::string> args) {
    args.insert(args.begin(), "iomd");
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    return ParseCommandLine(static_cast<int>(argv.size()), argv.data());
  }

  static constexpr const char* kVariables[] = {
      "IOM_MAX_BODY_MB", "IOM_DATA_DIR",  "IOM_LISTEN",
      "IOM_CONFIG",      "IOM_LOG_LEVEL", "IOM_DATABASE_URL"};
  std::string dir_;
};

TEST_F(ConfigPrecedenceTest, FileBeatsDefault) {
  const std::string file = WriteConfig("max-body-mb = 33\n");
  const ParsedCommandLine p = Parse({"--config", file});
  ASSERT_FALSE(p.exit_code) << p.output;
  EXPECT_EQ(p.config.max_body_mb, 33);
  EXPECT_EQ(p.config.config_file, file);
  EXPECT_EQ(p.config.data_dir, "./data");  // untouched keys keep defaults
}

TEST_F(ConfigPrecedenceTest, FlagBeatsEnvironment) {
  ::setenv("IOM_MAX_BODY_MB", "11", 1);
  ::setenv("IOM_DATA_DIR", "/from/env", 1);
  const ParsedCommandLine p =
      Parse({"--max-body-mb", "22", "--data-dir=/from/flag"});
  ASSERT_FALSE(p.exit_code) << p.output;
  EXPECT_EQ(p.config.max_body_mb, 22);
  EXPECT_EQ(p.config.data_dir, "/from/flag");
}

TEST_F(ConfigPrecedenceTest, FlagBeatsFile) {
  const std::string file =
      WriteConfig("max-body-mb = 33\ndata-dir = \"/from/file\"\n");
  const ParsedCommandLine p = Parse(
      {"--config", file, "--max-body-mb", "22", "--data-dir", "/from/flag"});
  ASSERT_FALSE(p.exit_code) << p.output;
  EXPECT_EQ(p.config.max_body_mb, 22);
  EXPECT_EQ(p.config.data_dir, "/from/flag");
}

TEST_F(ConfigPrecedenceTest, EnvironmentBeatsFile) {
  const std::string file = WriteConfig(
      "max-body-mb = 33\ndata-dir = \"/from/file\"\n"
      "listen = \"127.0.0.1:9999\"\n");
  ::setenv("IOM_MAX_BODY_MB", "11", 1);
  ::setenv("IOM_DATA_DIR", "/from/env", 1);
  const ParsedCommandLine p = Parse({"--config", file});
  ASSERT_FALSE(p.exit_code) << p.output;
  EXPECT_EQ(p.config.max_body_mb, 11);
  EXPECT_EQ(p.config.data_dir, "/from/env");
  EXPECT_EQ(p.config.listen, "127.0.0.1:9999");  // no IOM_LISTEN: the file's
}

TEST_F(ConfigPrecedenceTest, FlagBeatsEnvironmentBeatsFile) {
  const std::string file = WriteConfig("max-body-mb = 33\n");
  ::setenv("IOM_MAX_BODY_MB", "11", 1);
  const ParsedCommandLine p = Parse({"--config", file, "--max-body-mb=22"});
  ASSERT_FALSE(p.exit_code) << p.output;
  EXPECT_EQ(p.config.max_body_mb, 22);
}

TEST_F(ConfigPrecedenceTest, IomConfigNamesTheFile) {
  const std::string file = WriteConfig("max-body-mb = 33\n");
  ::setenv("IOM_CONFIG", file.c_str(), 1);
  const ParsedCommandLine p = Parse({});
  ASSERT_FALSE(p.exit_code) << p.output;
  EXPECT_EQ(p.config.max_body_mb, 33);
  EXPECT_EQ(p.config.config_file, file);
}

TEST_F(ConfigPrecedenceTest, ConfigFlagBeatsIomConfig) {
  const std::string file = WriteConfig("max-body-mb = 33\n");
  const std::string other = dir_ + "/other.toml";
  std::ofstream(other) << "max-body-mb = 44\n";
  ::setenv("IOM_CONFIG", other.c_str(), 1);
  const ParsedCommandLine p = Parse({"--config", file});
  ASSERT_FALSE(p.exit_code) << p.output;
  EXPECT_EQ(p.config.max_body_mb, 33);
  EXPECT_EQ(p.config.config_file, file);
}

TEST_F(ConfigPrecedenceTest, MissingConfigFileIsAnError) {
  const std::string missing = dir_ + "/nowhere.toml";
  const ParsedCommandLine by_flag = Parse({"--config", missing});
  ASSERT_TRUE(by_flag.exit_code);
  EXPECT_NE(*by_flag.exit_code, 0);
  EXPECT_NE(by_flag.output.find("nowhere.toml"), std::string::npos)
      << by_flag.output;

  ::setenv("IOM_CONFIG", missing.c_str(), 1);
  const ParsedCommandLine by_env = Parse({});
  ASSERT_TRUE(by_env.exit_code);
  EXPECT_NE(*by_env.exit_code, 0);
  EXPECT_NE(by_env.output.find("nowhere.toml"), std::string::npos)
      << by_env.output;
}

TEST_F(ConfigPrecedenceTest, UnknownFileKeyIsAnError) {
  const std::string file = WriteConfig("max_body_mb = 33\n");
  const ParsedCommandLine p = Parse({"--config", file});
  ASSERT_TRUE(p.exit_code);
  EXPECT_NE(*p.exit_code, 0);
  EXPECT_NE(p.output.find("max_body_mb"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find("max-body-mb"), std::string::npos) << p.output;
}

TEST_F(ConfigPrecedenceTest, TheLastOfARepeatedFlagWins) {
  const ParsedCommandLine p =
      Parse({"--data-dir", "/first", "--data-dir", "/second"});
  ASSERT_FALSE(p.exit_code) << p.output;
  EXPECT_EQ(p.config.data_dir, "/second");
}

TEST_F(ConfigPrecedenceTest, UnknownLogLevelIsAnError) {
  const ParsedCommandLine by_flag = Parse({"--log-level", "verbose"});
  ASSERT_TRUE(by_flag.exit_code);
  EXPECT_NE(*by_flag.exit_code, 0);
  ::setenv("IOM_LOG_LEVEL", "loud", 1);
  const ParsedCommandLine by_env = Parse({});
  ASSERT_TRUE(by_env.exit_code);
  EXPECT_NE(*by_env.exit_code, 0);
}

TEST_F(ConfigPrecedenceTest, PrintConfigShowsTheEffectiveValues) {
  const std::string file = WriteConfig("max-body-mb = 33\n");
  ::setenv("IOM_DATA_DIR", "/from/env", 1);
  const ParsedCommandLine p = Parse({"--config", file, "--print-config"});
  ASSERT_TRUE(p.exit_code);
  EXPECT_EQ(*p.exit_code, 0);
  EXPECT_NE(p.output.find("max-body-mb = 33\n"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find("data-dir = /from/env\n"), std::string::npos);
  EXPECT_NE(p.output.find("config = " + file + "\n"), std::string::npos);
}

// The store follows the data dir unless --database-url names another; a
// password in the URL never reaches the printed configuration.
TEST_F(ConfigPrecedenceTest, DatabaseUrlDefaultsToTheDataDirAndIsRedacted) {
  ParsedCommandLine p = Parse({"--data-dir", "/srv/iom", "--print-config"});
  EXPECT_NE(p.output.find("database-url = sqlite:/srv/iom\n"),
            std::string::npos)
      << p.output;
  EXPECT_EQ(EffectiveDatabaseUrl(p.config), "sqlite:/srv/iom");
  ::setenv("IOM_DATABASE_URL", "postgresql://iom:s3cret@db/iom", 1);
  p = Parse({"--print-config"});
  EXPECT_EQ(p.config.database_url, "postgresql://iom:s3cret@db/iom");
  EXPECT_NE(p.output.find("database-url = postgresql://iom:<redacted>@db/iom"),
            std::string::npos)
      << p.output;
  EXPECT_EQ(p.output.find("s3cret"), std::string::npos);
  p = Parse({"--database-url", "sqlite:/flag"});
  EXPECT_EQ(EffectiveDatabaseUrl(p.config), "sqlite:/flag");
}

// DefaultConfig() takes these from the components that own them
// (RecognizerConfig, MemoryConfig, RequestLimits, ServerOptions, VlmConfig,
// JobRunnerOptions); they are the values iomd has always shipped with
// (docs/operations.md).
TEST_F(ConfigPrecedenceTest, ComponentDefaultsReachTheDaemonUnchanged) {
  const ParsedCommandLine p = Parse({});
  ASSERT_FALSE(p.exit_code) << p.output;
  const DaemonConfig& c = p.config;
  EXPECT_EQ(c.worker_threads, 32);
  EXPECT_EQ(c.max_connections, 512);
  EXPECT_EQ(c.max_connections_per_address, 32);
  EXPECT_EQ(c.max_pending_heads_per_address, 8);
  EXPECT_EQ(c.max_inflight, 0);
  EXPECT_EQ(c.max_queued, 64);
  EXPECT_EQ(c.max_body_mb, 64);
  EXPECT_EQ(c.header_timeout_ms, 10'000);
  EXPECT_FALSE(c.accept_threshold);  // unset: the recognizer's own
  EXPECT_EQ(c.max_views_per_instance, 8);
  EXPECT_EQ(c.qr, "auto");
  EXPECT_TRUE(c.add_key_views);
  EXPECT_EQ(c.max_recall_frames, 3);
  EXPECT_EQ(c.ambiguity_threshold, 2);
  EXPECT_EQ(c.vlm_distill, "fallback");
  EXPECT_EQ(c.recall_verifier, "none");
  EXPECT_EQ(c.recall_vlm_deadline_ms, 1500);
  EXPECT_EQ(c.distill_vlm_deadline_ms, 60'000);
  EXPECT_EQ(c.vlm_timeout_ms, 60'000);
  EXPECT_EQ(c.vlm_max_retries, 2);
  EXPECT_EQ(c.vlm_max_concurrency, 4);
  EXPECT_EQ(c.vlm_response_format, "json_schema");
  EXPECT_EQ(c.job_workers, 1);
  EXPECT_EQ(c.job_max_attempts, 5);
}

}  // namespace
}  // namespace iom::daemon
