// col-env render end to end: the real binary writes PNGs, GIFs and frame folders
// that decode, and refuses bad flags with exit code 2 and a clear message.
#include <gif_lib.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "envsim/render/image_file.h"

namespace col::envsim {
namespace {

class RenderCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("col_render_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Runs `col-env render ARGS`; returns the exit code, stdout and stderr in *out.
  int Render(const std::string& args, std::string* out) {
    const std::filesystem::path log = dir_ / "out.txt";
    const std::string cmd =
        std::string(COL_ENV_BINARY) + " render " + args + " >" + log.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    std::ifstream in(log);
    out->assign(std::istreambuf_iterator<char>(in), {});
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  // The episode length col-env printed ("length=N").
  static int Length(const std::string& out) {
    // No std::regex: GCC 12 at -O1 with ASan warns (-Wmaybe-uninitialized) inside <regex>.
    const std::string key = "length=";
    const std::size_t at = out.find(key);
    const std::size_t digits = at == std::string::npos ? 0 : at + key.size();
    const bool found = at != std::string::npos && digits < out.size() &&
                       std::isdigit(static_cast<unsigned char>(out[digits]));
    EXPECT_TRUE(found) << out;
    return found ? std::stoi(out.substr(digits)) : -1;
  }

  std::filesystem::path dir_;
};

TEST_F(RenderCommandTest, PngOfAFrameDecodes) {
  std::string out;
  const std::string png = (dir_ / "f.png").string();
  ASSERT_EQ(
      Render("--env lunar-lander-continuous --policy heuristic --seed 1 --frame 20 --out " + png,
             &out),
      0)
      << out;
  auto image = ReadPng(png);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(image->width, 600);
  EXPECT_EQ(image->height, 400);
  ASSERT_EQ(Render("--env quadrotor-landing --policy random --seed 1 --out " + png, &out), 0)
      << out;
  image = ReadPng(png);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image->width, 800);
}

TEST_F(RenderCommandTest, GifHoldsEveryFrameOfTheEpisodeAtTheEnvFrameRate) {
  std::string out;
  const std::string path = (dir_ / "e.gif").string();
  ASSERT_EQ(Render("--env lunar-lander-continuous --policy heuristic --seed 2 --out " + path, &out),
            0)
      << out;
  const int length = Length(out);
  ASSERT_GT(length, 50);
  EXPECT_LT(std::filesystem::file_size(path), 1u << 20) << "under 1 MB";
  int error = 0;
  GifFileType* gif = DGifOpenFileName(path.c_str(), &error);
  ASSERT_NE(gif, nullptr);
  ASSERT_EQ(DGifSlurp(gif), GIF_OK);
  EXPECT_EQ(gif->ImageCount, length + 1) << "the reset frame and one per step";
  GraphicsControlBlock gcb;
  ASSERT_EQ(DGifSavedExtensionToGCB(gif, 1, &gcb), GIF_OK);
  EXPECT_EQ(gcb.DelayTime, 2);
  DGifCloseFile(gif, &error);

  ASSERT_EQ(Render("--env quadrotor-landing --policy heuristic --seed 2 --out " + path, &out), 0)
      << out;
  gif = DGifOpenFileName(path.c_str(), &error);
  ASSERT_NE(gif, nullptr);
  ASSERT_EQ(DGifSlurp(gif), GIF_OK);
  EXPECT_EQ(gif->ImageCount, Length(out) + 1);
  ASSERT_EQ(DGifSavedExtensionToGCB(gif, 1, &gcb), GIF_OK);
  EXPECT_EQ(gcb.DelayTime, 10) << "10 steps/s";
  DGifCloseFile(gif, &error);
}

TEST_F(RenderCommandTest, FolderGetsOneNumberedPngPerFrame) {
  std::string out;
  const std::string frames = (dir_ / "frames").string() + "/";
  ASSERT_EQ(Render("--env quadrotor-landing --policy heuristic --seed 0 --out " + frames, &out), 0)
      << out;
  const int length = Length(out);
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(frames))
    count += e.path().extension() == ".png";
  EXPECT_EQ(count, length + 1);
  EXPECT_TRUE(std::filesystem::exists(frames + "frame_000000.png"));
  char last[32];
  std::snprintf(last, sizeof last, "frame_%06d.png", length);
  EXPECT_TRUE(std::filesystem::exists(frames + last));
}

TEST_F(RenderCommandTest, BadFlagsExitTwoWithAClearMessage) {
  const std::string png = (dir_ / "x.png").string();
  struct Case {
    std::string args, message;
  } cases[] = {
      {"--env lunar-lander-continuous --out " + (dir_ / "x.bmp").string(),
       "expected FILE.png, FILE.gif"},
      {"--env no-such-env --out " + png, "no-such-env"},
      {"--env lunar-lander-continuous --policy sideways --out " + png, "--policy 'sideways'"},
      {"--env lunar-lander-continuous --frame 5000 --out " + png, "has frames 0-"},
      {"--env lunar-lander-continuous --frame 3 --out " + (dir_ / "x.gif").string(), "--frame"},
      {"--env lunar-lander-continuous --policy checkpoint:" + (dir_ / "no-run").string() +
           " --out " + png,
       "no learner checkpoint"},
      {"--env lunar-lander-continuous --frame -4 --out " + png, "--frame"},
  };
  for (const Case& c : cases) {
    std::string out;
    EXPECT_EQ(Render(c.args, &out), 2) << c.args << "\n" << out;
    EXPECT_NE(out.find(c.message), std::string::npos) << c.args << "\n" << out;
  }
  EXPECT_FALSE(std::filesystem::exists(png)) << "nothing written on a usage error";
}

}  // namespace
}  // namespace col::envsim
