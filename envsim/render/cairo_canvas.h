// Internal to envsim/render: the Cairo surface a renderer draws one frame on,
// its copy into an Image, and the drawing helpers the renderers share. Only the
// renderers' .cc files include this header (it pulls in cairo.h).
// A CairoCanvas is not thread-safe: one owner.
#pragma once

#include <cairo.h>

#include <string>

#include "envsim/render/renderer.h"

namespace col::envsim::render_internal {

// An RGB colour with components in [0, 1].
struct Rgb {
  double r = 0, g = 0, b = 0;
};

class CairoCanvas {
 public:
  CairoCanvas(int width, int height);
  ~CairoCanvas();
  CairoCanvas(const CairoCanvas&) = delete;
  CairoCanvas& operator=(const CairoCanvas&) = delete;

  cairo_t* cr() { return cr_; }
  int width() const { return width_; }
  int height() const { return height_; }

  // Flushes the drawing and copies the surface into *image (resized to fit).
  void CopyTo(Image* image);

 private:
  int width_, height_;
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

void SetColor(cairo_t* cr, const Rgb& c);
// A closed polygon through `n` (x, y) pairs in user coordinates.
void PolygonPath(cairo_t* cr, const double (*points)[2], int n);
// `text` in the monospace face at device pixel (x, baseline y), whatever the
// current transformation is.
void DrawText(cairo_t* cr, double x, double y, double size, const Rgb& color,
              const std::string& text);
// An arrow from (x0, y0) to (x1, y1) in device pixels, with a head of `head` pixels.
void DrawArrow(cairo_t* cr, double x0, double y0, double x1, double y1, double head,
               double line_width, const Rgb& color);

}  // namespace col::envsim::render_internal
