#include "envsim/render/image_file.h"

#include <cairo.h>
#include <fcntl.h>
#include <gif_lib.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <unordered_map>
#include <utility>
#include <vector>

namespace col::envsim {
namespace {

// A Cairo RGB24 surface holding `image` (the caller destroys it).
cairo_surface_t* ToSurface(const Image& image) {
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height);
  unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.at(x, y);
      row[x] = (uint32_t{p[0]} << 16) | (uint32_t{p[1]} << 8) | p[2];
    }
  }
  cairo_surface_mark_dirty(s);
  return s;
}

uint32_t Pack(const uint8_t* p) { return (uint32_t{p[0]} << 16) | (uint32_t{p[1]} << 8) | p[2]; }

}  // namespace

Status WritePng(const Image& image, const std::string& path) {
  COL_CHECK(image.rgb.size() == static_cast<size_t>(image.width) * image.height * 3);
  cairo_surface_t* s = ToSurface(image);
  const cairo_status_t st = cairo_surface_write_to_png(s, path.c_str());
  cairo_surface_destroy(s);
  if (st != CAIRO_STATUS_SUCCESS) {
    return Unavailable(path + ": cannot write PNG: " + cairo_status_to_string(st));
  }
  return Status::Ok();
}

Result<Image> ReadPng(const std::string& path) {
  if (!std::filesystem::exists(path)) return NotFound(path + ": no such file");
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  const cairo_status_t st = cairo_surface_status(s);
  if (st != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    return DataLoss(path + ": not a readable PNG: " + cairo_status_to_string(st));
  }
  Image image;
  image.width = cairo_image_surface_get_width(s);
  image.height = cairo_image_surface_get_height(s);
  image.rgb.resize(static_cast<size_t>(image.width) * image.height * 3);
  const unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  uint8_t* out = image.rgb.data();
  for (int y = 0; y < image.height; ++y) {
    const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < image.width; ++x) {
      *out++ = static_cast<uint8_t>(row[x] >> 16);  // opaque PNGs: no premultiplication
      *out++ = static_cast<uint8_t>(row[x] >> 8);
      *out++ = static_cast<uint8_t>(row[x]);
    }
  }
  cairo_surface_destroy(s);
  return image;
}

struct GifWriter::State {
  static constexpr int kExact = 39;         // most frequent colours of the first frame, kept exact
  static constexpr int kTransparent = 255;  // the index of "unchanged since the last frame"

  GifFileType* gif = nullptr;
  std::string path;
  int width = 0, height = 0;
  int delay_cs = 2;
  std::vector<uint32_t> palette;                // 0x00RRGGBB, index = position
  std::unordered_map<uint32_t, uint8_t> cache;  // colour -> nearest palette index
  std::vector<uint8_t> previous;                // the last frame's indices
  std::vector<uint8_t> current;

  void BuildPalette(const Image& first) {
    std::unordered_map<uint32_t, int> count;
    for (size_t i = 0; i < first.rgb.size(); i += 3) ++count[Pack(&first.rgb[i])];
    std::vector<std::pair<int, uint32_t>> ranked;
    for (const auto& [c, n] : count) ranked.push_back({n, c});
    std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    for (int i = 0; i < kExact && i < static_cast<int>(ranked.size()); ++i) {
      palette.push_back(ranked[i].second);
    }
    for (int r = 0; r < 6; ++r) {
      for (int g = 0; g < 6; ++g) {
        for (int b = 0; b < 6; ++b) {
          palette.push_back((uint32_t(r * 51) << 16) | (uint32_t(g * 51) << 8) | uint32_t(b * 51));
        }
      }
    }
    while (palette.size() < 256) palette.push_back(0);  // the transparent slot and any spare
  }

  uint8_t Index(uint32_t c) {
    const auto it = cache.find(c);
    if (it != cache.end()) return it->second;
    const int r = c >> 16, g = (c >> 8) & 0xff, b = c & 0xff;
    int best = 0;
    long best_d = -1;
    for (int i = 0; i < kTransparent; ++i) {
      const int dr = r - static_cast<int>(palette[i] >> 16);
      const int dg = g - static_cast<int>((palette[i] >> 8) & 0xff);
      const int db = b - static_cast<int>(palette[i] & 0xff);
      const long d = 2L * dr * dr + 4L * dg * dg + 3L * db * db;
      if (best_d < 0 || d < best_d) best_d = d, best = i;
    }
    cache.emplace(c, static_cast<uint8_t>(best));
    return static_cast<uint8_t>(best);
  }

  Status Error(const char* what) const {
    return DataLoss(path + ": " + what + ": " + GifErrorString(gif ? gif->Error : 0));
  }
};

GifWriter::GifWriter(std::unique_ptr<State> state) : state_(std::move(state)) {}

GifWriter::~GifWriter() { (void)Close(); }

Result<std::unique_ptr<GifWriter>> GifWriter::Open(const std::string& path, int width, int height,
                                                   double frames_per_second) {
  COL_CHECK(width > 0 && height > 0 && frames_per_second > 0);
  auto s = std::make_unique<State>();
  s->path = path;
  s->width = width;
  s->height = height;
  s->delay_cs = std::max(1, static_cast<int>(std::lround(100.0 / frames_per_second)));
  // giflib's EGifOpenFileName creates files readable by their owner only.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return Unavailable(path + ": cannot create GIF: " + std::strerror(errno));
  int error = 0;
  s->gif = EGifOpenFileHandle(fd, &error);  // owns fd from here
  if (s->gif == nullptr) {
    ::close(fd);
    return Unavailable(path + ": cannot create GIF: " + GifErrorString(error));
  }
  return std::unique_ptr<GifWriter>(new GifWriter(std::move(s)));
}

Status GifWriter::Add(const Image& frame) {
  State& s = *state_;
  if (s.gif == nullptr) return FailedPrecondition(s.path + ": GIF already closed");
  if (frame.width != s.width || frame.height != s.height) {
    return InvalidArgument(s.path + ": frame is " + std::to_string(frame.width) + "x" +
                           std::to_string(frame.height) + ", the GIF is " +
                           std::to_string(s.width) + "x" + std::to_string(s.height));
  }
  const bool first = frames_ == 0;
  if (first) {
    s.BuildPalette(frame);
    GifColorType colors[256];
    for (int i = 0; i < 256; ++i) {
      colors[i] = {static_cast<GifByteType>(s.palette[i] >> 16),
                   static_cast<GifByteType>(s.palette[i] >> 8),
                   static_cast<GifByteType>(s.palette[i])};
    }
    ColorMapObject* map = GifMakeMapObject(256, colors);
    EGifSetGifVersion(s.gif, true);
    const int ok = EGifPutScreenDesc(s.gif, s.width, s.height, 8, 0, map);
    GifFreeMapObject(map);
    if (ok != GIF_OK) return s.Error("writing the screen descriptor");
    // NETSCAPE2.0: loop forever.
    const GifByteType app[] = "NETSCAPE2.0";
    const GifByteType loop[] = {1, 0, 0};
    if (EGifPutExtensionLeader(s.gif, APPLICATION_EXT_FUNC_CODE) != GIF_OK ||
        EGifPutExtensionBlock(s.gif, 11, app) != GIF_OK ||
        EGifPutExtensionBlock(s.gif, 3, loop) != GIF_OK ||
        EGifPutExtensionTrailer(s.gif) != GIF_OK) {
      return s.Error("writing the loop extension");
    }
    s.previous.assign(static_cast<size_t>(s.width) * s.height, 0);
  }
  s.current.resize(static_cast<size_t>(s.width) * s.height);
  for (size_t i = 0; i < s.current.size(); ++i) s.current[i] = s.Index(Pack(&frame.rgb[i * 3]));

  // The rectangle that changed since the last frame (all of the first).
  int x0 = 0, y0 = 0, x1 = s.width - 1, y1 = s.height - 1;
  if (!first) {
    x0 = s.width, y0 = s.height, x1 = -1, y1 = -1;
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        const size_t i = static_cast<size_t>(y) * s.width + x;
        if (s.current[i] != s.previous[i]) {
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        }
      }
    }
    if (x1 < 0) x0 = x1 = y0 = y1 = 0;  // nothing changed: one transparent pixel keeps the time
  }
  GraphicsControlBlock gcb;
  gcb.DisposalMode = DISPOSE_DO_NOT;
  gcb.UserInputFlag = false;
  gcb.DelayTime = s.delay_cs;
  gcb.TransparentColor = first ? NO_TRANSPARENT_COLOR : State::kTransparent;
  GifByteType ext[4];
  const size_t ext_len = EGifGCBToExtension(&gcb, ext);
  if (EGifPutExtension(s.gif, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(ext_len), ext) != GIF_OK) {
    return s.Error("writing a frame's control block");
  }
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  if (EGifPutImageDesc(s.gif, x0, y0, w, h, false, nullptr) != GIF_OK) {
    return s.Error("writing a frame's descriptor");
  }
  std::vector<GifPixelType> line(w);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const size_t i = static_cast<size_t>(y) * s.width + x;
      line[x - x0] = (!first && s.current[i] == s.previous[i]) ? State::kTransparent : s.current[i];
    }
    if (EGifPutLine(s.gif, line.data(), w) != GIF_OK) return s.Error("writing a frame");
  }
  std::swap(s.previous, s.current);
  ++frames_;
  return Status::Ok();
}

Status GifWriter::Close() {
  State& s = *state_;
  if (s.gif == nullptr) return Status::Ok();
  int error = 0;
  const int ok = EGifCloseFile(s.gif, &error);
  s.gif = nullptr;
  if (ok != GIF_OK) return DataLoss(s.path + ": closing the GIF: " + GifErrorString(error));
  return Status::Ok();
}

}  // namespace col::envsim
