#include "splatrig/io/file_bytes.h"

#include <gtest/gtest.h>

#include <cstring>

#include "test_support.h"

namespace splatrig::io {
namespace {

using splatrig::testing::TempDir;

TEST(FileBytes, OpensMapsAndReportsMissingFiles) {
  TempDir tmp;
  const std::string text = "hello splats";
  splatrig::testing::write_bytes(tmp.file("a.bin"), std::as_bytes(std::span(text)));
  auto f = FileBytes::open(tmp.file("a.bin"));
  ASSERT_TRUE(f);
  ASSERT_EQ(f->size(), text.size());
  EXPECT_EQ(std::memcmp(f->bytes().data(), text.data(), text.size()), 0);
  splatrig::testing::write_bytes(tmp.file("empty.bin"), {});
  auto e = FileBytes::open(tmp.file("empty.bin"));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->size(), 0u);
  auto m = FileBytes::open(tmp.file("missing.bin"));
  ASSERT_FALSE(m);
  EXPECT_EQ(m.status().code(), ErrorCode::kUnreadable);
  EXPECT_NE(m.status().to_string().find("missing.bin: cannot open: No such file"),
            std::string::npos) << m.status().to_string();
  auto d = FileBytes::open(tmp.path().string());
  ASSERT_FALSE(d);
  EXPECT_NE(d.status().message().find("directory"), std::string::npos);
}

TEST(WriteFileAtomic, RenamesOnSuccessAndLeavesNothingOnFailure) {
  TempDir tmp;
  const std::string path = tmp.file("out.ply");
  ASSERT_TRUE(write_file_atomic(path, [](std::FILE* out) {
    std::fputs("first", out);
    return Status::ok();
  }));
  // A failing writer: the old file stays as it was and no temporary is left.
  const Status s = write_file_atomic(path, [](std::FILE* out) {
    std::fputs("half-writ", out);
    return write_error("simulated failure");
  });
  EXPECT_FALSE(s);
  EXPECT_EQ(s.code(), ErrorCode::kWriteFailed);
  EXPECT_EQ(s.file(), path);
  EXPECT_EQ(tmp.entries(), std::vector<std::string>{"out.ply"});
  const auto bytes = splatrig::testing::read_bytes(path);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()), "first");
  // An unwritable place.
  const Status d = write_file_atomic(tmp.file("no/dir/x.ply"), [](std::FILE*) { return Status::ok(); });
  EXPECT_EQ(d.code(), ErrorCode::kWriteFailed);
  EXPECT_NE(d.to_string().find("x.ply: cannot create output"), std::string::npos) << d.to_string();
}

TEST(WriteTextFileAtomic, WritesTheBytesVerbatimAndReplacesTheOldFile) {
  TempDir tmp;
  const std::string path = tmp.file("report.json");
  auto read_text = [&] {
    const auto bytes = splatrig::testing::read_bytes(path);
    return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  };
  ASSERT_TRUE(write_text_file_atomic(path, "an old, longer text\n", "report"));
  const std::string text("{\"a\": 1}\r\n\0tail", 15);  // no newline translation, NUL kept
  ASSERT_TRUE(write_text_file_atomic(path, text, "report"));
  EXPECT_EQ(read_text(), text);
  ASSERT_TRUE(write_text_file_atomic(path, ""));
  EXPECT_EQ(read_text(), "");
  const std::byte raw[] = {std::byte{0}, std::byte{0xFF}, std::byte{'\n'}};
  ASSERT_TRUE(write_bytes_file_atomic(path, raw, "binding"));
  EXPECT_EQ(read_text(), std::string("\0\xFF\n", 3));
  EXPECT_EQ(tmp.entries(), std::vector<std::string>{"report.json"});
  // Errors name the file.
  const Status d = write_text_file_atomic(tmp.file("no/dir/x.json"), "{}", "report");
  EXPECT_EQ(d.code(), ErrorCode::kWriteFailed);
  EXPECT_EQ(d.file(), tmp.file("no/dir/x.json"));
}

TEST(LowerExtension, Basics) {
  EXPECT_EQ(lower_extension("a/b/Avatar.PLY"), ".ply");
  EXPECT_EQ(lower_extension("x.splat"), ".splat");
  EXPECT_EQ(lower_extension("noext"), "");
}

}  // namespace
}  // namespace splatrig::io
