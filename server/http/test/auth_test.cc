#include "server/http/auth.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>

namespace iom::http {
namespace {

using ::testing::HasSubstr;

TEST(AuthTest, HashTokenIsSha256Hex) {
  // SHA-256("test"), a published test vector.
  EXPECT_EQ(HashToken("test"),
            "sha256:"
            "9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08");
}

TEST(AuthTest, AuthenticatesHashedAndPlainTokens) {
  auto store = ParseTokensText(
      "# fleet tokens\n"
      "\n"
      "robot-7   write  " +
          HashToken("s3cret-robot") +
          "\n"
          "  ops\tadmin plain:ops-token-123   # trailing comment\r\n"
          "viewer read " +
          HashToken("view") + "\n",
      "tokens", nullptr);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_EQ(store->size(), 3u);
  auto p = store->Authenticate("s3cret-robot");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->name, "robot-7");
  EXPECT_EQ(p->scope, Scope::kWrite);
  p = store->Authenticate("ops-token-123");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->name, "ops");
  EXPECT_EQ(p->scope, Scope::kAdmin);
  EXPECT_FALSE(store->Authenticate("ops-token-12"));
  EXPECT_FALSE(store->Authenticate(""));
  EXPECT_FALSE(store->Authenticate(std::string(5000, 'a')));
  // The hash is not the token.
  EXPECT_FALSE(store->Authenticate(HashToken("s3cret-robot")));
}

TEST(AuthTest, ParseErrorsNameTheLine) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case kCases[] = {
      {"a read\n", "tokens:1"},
      {"\n\na superuser plain:x\n", "tokens:3: scope"},
      {"a read sha256:abcd\n", "tokens:1"},
      {"a read md5:abcd\n", "sha256: or plain:"},
      {"bad/name read plain:x\n", "name"},
      {"a read plain:x\na write plain:y\n", "tokens:2: duplicate token name"},
      {"a read plain:x\nb write plain:x\n", "same as the token of 'a'"},
      {"a read plain:has\"quote\n", "plain token"},
      {"a read plain:x extra\n", "tokens:1"},
  };
  for (const Case& c : kCases) {
    auto store = ParseTokensText(c.text, "tokens", nullptr);
    ASSERT_FALSE(store.ok()) << c.text;
    EXPECT_EQ(store.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(store.status().message(), HasSubstr(c.message)) << c.text;
  }
}

TEST(AuthTest, PlainTokensWarn) {
  std::vector<std::string> warnings;
  auto store = ParseTokensText("dev admin plain:abc\n", "f", &warnings);
  ASSERT_TRUE(store.ok());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("plain text"));
}

TEST(AuthTest, LoadsFileAndWarnsWhenWorldReadable) {
  std::string path = ::testing::TempDir() + "/iom_tokens_test";
  {
    std::ofstream out(path);
    out << "r1 read " << HashToken("tok-1") << "\n";
  }
  ::chmod(path.c_str(), 0644);
  std::vector<std::string> warnings;
  auto store = LoadTokensFile(path, &warnings);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_TRUE(store->Authenticate("tok-1"));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("readable by every user"));
  ::chmod(path.c_str(), 0600);
  warnings.clear();
  ASSERT_TRUE(LoadTokensFile(path, &warnings).ok());
  EXPECT_TRUE(warnings.empty());
  std::remove(path.c_str());
  EXPECT_EQ(LoadTokensFile(path, nullptr).status().code(),
            StatusCode::kNotFound);
}

TEST(AuthTest, EnvFormatAndMerge) {
  auto env = ParseTokensEnv("a:read:tok-a,b:admin:" + HashToken("tok-b") + ",");
  ASSERT_TRUE(env.ok()) << env.status().ToString();
  EXPECT_EQ(env->Authenticate("tok-a")->name, "a");
  EXPECT_EQ(env->Authenticate("tok-b")->scope, Scope::kAdmin);
  EXPECT_FALSE(ParseTokensEnv("a:read").ok());
  EXPECT_FALSE(ParseTokensEnv("a:root:x").ok());
  EXPECT_THAT(ParseTokensEnv("x:read:t1,y:read:t1").status().message(),
              HasSubstr("IOM_TOKENS entry 2"));

  auto file = ParseTokensText("c write plain:tok-c\n", "f", nullptr);
  ASSERT_TRUE(file.ok());
  ASSERT_TRUE(file->Merge(*env).ok());
  EXPECT_EQ(file->size(), 3u);
  EXPECT_FALSE(file->Merge(*env).ok());  // duplicates
}

TEST(AuthTest, ParseBearer) {
  EXPECT_EQ(ParseBearer("Bearer abc.DEF-_~+/=="), "abc.DEF-_~+/==");
  EXPECT_EQ(ParseBearer("bearer   tok "), "tok");
  EXPECT_FALSE(ParseBearer("Basic dXNlcjpwYXNz"));
  EXPECT_FALSE(ParseBearer("Bearer"));
  EXPECT_FALSE(ParseBearer("Bearer "));
  EXPECT_FALSE(ParseBearer("Bearertok"));
  EXPECT_FALSE(ParseBearer("Bearer a b"));
  EXPECT_FALSE(ParseBearer("Bearer ="));
  EXPECT_FALSE(ParseBearer("Bearer " + std::string(4097, 'a')));
}

TEST(AuthTest, ScopesAreOrdered) {
  EXPECT_TRUE(ScopeAllows(Scope::kAdmin, Scope::kWrite));
  EXPECT_TRUE(ScopeAllows(Scope::kWrite, Scope::kRead));
  EXPECT_FALSE(ScopeAllows(Scope::kRead, Scope::kWrite));
  EXPECT_FALSE(ScopeAllows(Scope::kNone, Scope::kRead));
  EXPECT_EQ(ParseScope("write"), Scope::kWrite);
  EXPECT_FALSE(ParseScope("Write"));
  EXPECT_EQ(ScopeName(Scope::kAdmin), "admin");
}

}  // namespace
}  // namespace iom::http
