#include "server/net/static_files.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace krhr::server {
namespace {

namespace fs = std::filesystem;

class StaticFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    base = fs::temp_directory_path() / ("krhr_static_" + std::to_string(::getpid()));
    fs::create_directories(base / "web" / "js");
    std::ofstream(base / "web" / "index.html") << "<p>x</p>";
    std::ofstream(base / "web" / "js" / "app.mjs") << "export {}";
    std::ofstream(base / "secret.txt") << "no";
    fs::create_symlink(base / "secret.txt", base / "web" / "link.txt");
    root = fs::canonical(base / "web");
  }
  void TearDown() override { fs::remove_all(base); }
  fs::path base;
  fs::path root;
};

TEST_F(StaticFiles, ResolvesFilesAndIndexes) {
  EXPECT_EQ(resolve_static_file(root, "/"), root / "index.html");
  EXPECT_EQ(resolve_static_file(root, "/js/app.mjs"), root / "js" / "app.mjs");
  EXPECT_EQ(resolve_static_file(root, "/js/app%2Emjs"), root / "js" / "app.mjs");
  EXPECT_EQ(resolve_static_file(root, "/missing.js"), std::nullopt);
  EXPECT_EQ(resolve_static_file(root, "/js"), std::nullopt);  // no index.html there
}

TEST_F(StaticFiles, NeverLeavesTheRoot) {
  EXPECT_EQ(resolve_static_file(root, "/../secret.txt"), std::nullopt);
  EXPECT_EQ(resolve_static_file(root, "/js/../../secret.txt"), std::nullopt);
  EXPECT_EQ(resolve_static_file(root, "/%2e%2e/secret.txt"), std::nullopt);
  EXPECT_EQ(resolve_static_file(root, "/..%2fsecret.txt"), std::nullopt);
  EXPECT_EQ(resolve_static_file(root, "/link.txt"), std::nullopt);  // symlink outside
  EXPECT_EQ(resolve_static_file(root, "/index.html%00.png"), std::nullopt);
  EXPECT_EQ(resolve_static_file(root, "relative"), std::nullopt);
}

TEST(MimeType, KnowsTheTypesTheUiUses) {
  EXPECT_EQ(mime_type("a/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(mime_type("app.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("app.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("x.wasm"), "application/wasm");
  EXPECT_EQ(mime_type("x.SVG"), "image/svg+xml");
  EXPECT_EQ(mime_type("s.css"), "text/css; charset=utf-8");
  EXPECT_EQ(mime_type("d.json"), "application/json");
  EXPECT_EQ(mime_type("i.png"), "image/png");
  EXPECT_EQ(mime_type("blob"), "application/octet-stream");
  EXPECT_EQ(cache_control("index.html"), "no-cache");
}

}  // namespace
}  // namespace krhr::server
