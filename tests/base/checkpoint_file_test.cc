#include "idl/checkpoint_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace col {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          (name + "." + std::to_string(::getpid()) + ".ckpt"))
      .string();
}

TEST(CheckpointFileTest, RoundTripsAndLeavesNoTemporary) {
  const std::string path = TempPath("roundtrip");
  const std::string payload(100000, 'p');
  ASSERT_TRUE(WriteCheckpointFile(path, "col.test.v1", payload).ok());
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  auto back = ReadCheckpointFile(path, "col.test.v1");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(*back, payload);
  std::filesystem::remove(path);
}

TEST(CheckpointFileTest, RefusesWrongFormatTruncationAndCorruption) {
  const std::string path = TempPath("bad");
  ASSERT_TRUE(WriteCheckpointFile(path, "col.test.v1", std::string(5000, 'x')).ok());
  EXPECT_EQ(ReadCheckpointFile(path, "col.other.v1").status().code(), StatusCode::kDataLoss);

  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  Status truncated = ReadCheckpointFile(path, "col.test.v1").status();
  EXPECT_EQ(truncated.code(), StatusCode::kDataLoss);
  EXPECT_NE(truncated.message().find(path), std::string::npos);

  bytes[bytes.size() - 10] ^= 0x5a;  // flip payload bits: parses, checksum fails
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  Status corrupt = ReadCheckpointFile(path, "col.test.v1").status();
  EXPECT_EQ(corrupt.code(), StatusCode::kDataLoss);
  EXPECT_NE(corrupt.message().find("checksum"), std::string::npos);
  std::filesystem::remove(path);

  EXPECT_EQ(ReadCheckpointFile(path, "col.test.v1").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace col
