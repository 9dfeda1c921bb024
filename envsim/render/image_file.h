// Image files: PNG (through Cairo) and animated GIF (giflib, a palette this
// file computes). Free functions on plain values are safe for concurrent use on
// distinct paths; a GifWriter is not thread-safe: one owner.
#pragma once

#include <memory>
#include <string>

#include "envsim/render/renderer.h"
#include "idl/base/status.h"

namespace col::envsim {

// Writes `image` as an 8-bit RGB PNG. Unavailable when the file cannot be written.
Status WritePng(const Image& image, const std::string& path);

// Reads a PNG written by WritePng (or any PNG Cairo reads) back as RGB.
// NotFound when missing, DataLoss when not a readable PNG.
Result<Image> ReadPng(const std::string& path);

// An animated GIF written frame by frame, looping forever. The palette is fixed
// when the first frame arrives: the most frequent colours of that frame, exact,
// plus a 6x6x6 colour cube for colours that appear later (engine flames); every
// pixel maps to its nearest entry, without dithering. Each later frame stores only
// the rectangle that changed, with unchanged pixels transparent, so a lander
// episode of a few hundred 600x400 frames stays well under 1 MB.
class GifWriter {
 public:
  // Opens `path`. `frames_per_second` sets every frame's delay, rounded to the
  // GIF's 1/100 s (50 fps: 2/100 s). Unavailable when the file cannot be created.
  static Result<std::unique_ptr<GifWriter>> Open(const std::string& path, int width, int height,
                                                 double frames_per_second);
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  // Appends a frame. InvalidArgument when its size is not the writer's.
  Status Add(const Image& frame);
  // Writes the trailer and closes the file; DataLoss when that fails. Called by
  // the destructor if not called before (errors then go unreported).
  Status Close();

  int frames() const { return frames_; }

 private:
  struct State;  // giflib's handle and the palette; keeps gif_lib.h out of this header
  explicit GifWriter(std::unique_ptr<State> state);

  std::unique_ptr<State> state_;
  int frames_ = 0;
};

}  // namespace col::envsim
