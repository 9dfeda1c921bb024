// PNG files round-trip; GIFs decode with giflib to the frames, size, delay and
// loop written.
#include "envsim/render/image_file.h"

#include <gif_lib.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>

namespace col::envsim {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("col_image_file_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

Image Checker(int w, int h, int offset) {
  Image image{w, h, std::vector<uint8_t>(static_cast<size_t>(w) * h * 3)};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint8_t* p = image.rgb.data() + (static_cast<size_t>(y) * w + x) * 3;
      const bool on = ((x + offset) / 4 + y / 4) % 2 == 0;
      p[0] = on ? 128 : 0;
      p[1] = on ? 102 : 0;
      p[2] = on ? 230 : 0;
    }
  }
  return image;
}

TEST(Png, RoundTripsExactly) {
  const std::string path = TempPath("a.png");
  Image image = Checker(37, 21, 0);
  image.rgb[5] = 7;  // one odd value
  ASSERT_TRUE(WritePng(image, path).ok());
  auto back = ReadPng(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->width, 37);
  EXPECT_EQ(back->height, 21);
  EXPECT_EQ(back->rgb, image.rgb);
  std::filesystem::remove(path);
}

TEST(Png, MissingAndGarbageFilesAreErrors) {
  EXPECT_EQ(ReadPng(TempPath("none.png")).status().code(), StatusCode::kNotFound);
  const std::string path = TempPath("garbage.png");
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("not a png", f);
  std::fclose(f);
  EXPECT_EQ(ReadPng(path).status().code(), StatusCode::kDataLoss);
  std::filesystem::remove(path);
  EXPECT_EQ(WritePng(Checker(4, 4, 0), "/nonexistent-dir/x.png").code(), StatusCode::kUnavailable);
}

TEST(Gif, DecodesToTheFramesWrittenWithDelayAndLoop) {
  const std::string path = TempPath("a.gif");
  {
    auto gif = GifWriter::Open(path, 40, 24, 50.0);
    ASSERT_TRUE(gif.ok()) << gif.status().ToString();
    ASSERT_TRUE((*gif)->Add(Checker(40, 24, 0)).ok());
    ASSERT_TRUE((*gif)->Add(Checker(40, 24, 0)).ok());  // unchanged
    ASSERT_TRUE((*gif)->Add(Checker(40, 24, 4)).ok());  // shifted
    EXPECT_EQ((*gif)->Add(Checker(8, 8, 0)).code(), StatusCode::kInvalidArgument);
    ASSERT_TRUE((*gif)->Close().ok());
    EXPECT_EQ((*gif)->frames(), 3);
  }
  int error = 0;
  GifFileType* gif = DGifOpenFileName(path.c_str(), &error);
  ASSERT_NE(gif, nullptr) << GifErrorString(error);
  ASSERT_EQ(DGifSlurp(gif), GIF_OK) << GifErrorString(gif->Error);
  EXPECT_EQ(gif->SWidth, 40);
  EXPECT_EQ(gif->SHeight, 24);
  ASSERT_EQ(gif->ImageCount, 3);
  for (int i = 0; i < gif->ImageCount; ++i) {
    GraphicsControlBlock gcb;
    ASSERT_EQ(DGifSavedExtensionToGCB(gif, i, &gcb), GIF_OK);
    EXPECT_EQ(gcb.DelayTime, 2) << "50 frames/s is 2/100 s";
  }
  // The first frame is the whole picture; its purple squares are exact.
  const SavedImage& first = gif->SavedImages[0];
  EXPECT_EQ(first.ImageDesc.Width, 40);
  const ColorMapObject* map = gif->SColorMap;
  ASSERT_NE(map, nullptr);
  const GifColorType c0 = map->Colors[first.RasterBits[0]];
  EXPECT_EQ(c0.Red, 128);
  EXPECT_EQ(c0.Green, 102);
  EXPECT_EQ(c0.Blue, 230);
  // The unchanged frame stores one transparent pixel, not the picture again.
  EXPECT_EQ(gif->SavedImages[1].ImageDesc.Width * gif->SavedImages[1].ImageDesc.Height, 1);
  bool loops = false;
  for (int i = 0; i < first.ExtensionBlockCount; ++i) {
    const ExtensionBlock& e = first.ExtensionBlocks[i];
    loops |= e.Function == APPLICATION_EXT_FUNC_CODE && e.ByteCount == 11 &&
             std::memcmp(e.Bytes, "NETSCAPE2.0", 11) == 0;
  }
  for (int i = 0; i < gif->ExtensionBlockCount; ++i) {
    const ExtensionBlock& e = gif->ExtensionBlocks[i];
    loops |= e.Function == APPLICATION_EXT_FUNC_CODE && e.ByteCount == 11 &&
             std::memcmp(e.Bytes, "NETSCAPE2.0", 11) == 0;
  }
  EXPECT_TRUE(loops) << "NETSCAPE2.0 loop extension";
  DGifCloseFile(gif, &error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace col::envsim
