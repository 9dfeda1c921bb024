#include "envsim/render/cairo_canvas.h"

#include <cmath>
#include <cstdint>

#include "idl/base/status.h"

namespace col::envsim {

namespace render_internal {

CairoCanvas::CairoCanvas(int width, int height)
    : width_(width),
      height_(height),
      surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height)),
      cr_(cairo_create(surface_)) {
  COL_CHECK_MSG(cairo_surface_status(surface_) == CAIRO_STATUS_SUCCESS,
                "cairo_image_surface_create failed");
}

CairoCanvas::~CairoCanvas() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

void CairoCanvas::CopyTo(Image* image) {
  cairo_surface_flush(surface_);
  image->width = width_;
  image->height = height_;
  image->rgb.resize(static_cast<size_t>(width_) * height_ * 3);
  const unsigned char* data = cairo_image_surface_get_data(surface_);
  const int stride = cairo_image_surface_get_stride(surface_);
  uint8_t* out = image->rgb.data();
  for (int y = 0; y < height_; ++y) {
    const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < width_; ++x) {
      const uint32_t p = row[x];  // CAIRO_FORMAT_RGB24: 0x00RRGGBB in native byte order
      *out++ = static_cast<uint8_t>(p >> 16);
      *out++ = static_cast<uint8_t>(p >> 8);
      *out++ = static_cast<uint8_t>(p);
    }
  }
}

void SetColor(cairo_t* cr, const Rgb& c) { cairo_set_source_rgb(cr, c.r, c.g, c.b); }

void PolygonPath(cairo_t* cr, const double (*points)[2], int n) {
  cairo_new_path(cr);
  for (int i = 0; i < n; ++i) cairo_line_to(cr, points[i][0], points[i][1]);
  cairo_close_path(cr);
}

void DrawText(cairo_t* cr, double x, double y, double size, const Rgb& color,
              const std::string& text) {
  cairo_save(cr);
  cairo_identity_matrix(cr);
  cairo_select_font_face(cr, "DejaVu Sans Mono", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  SetColor(cr, color);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, text.c_str());
  cairo_restore(cr);
}

void DrawArrow(cairo_t* cr, double x0, double y0, double x1, double y1, double head,
               double line_width, const Rgb& color) {
  const double dx = x1 - x0, dy = y1 - y0;
  const double len = std::hypot(dx, dy);
  if (len < 1e-9) return;
  const double ux = dx / len, uy = dy / len;
  cairo_save(cr);
  cairo_identity_matrix(cr);
  SetColor(cr, color);
  cairo_set_line_width(cr, line_width);
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x1 - ux * head * 0.6, y1 - uy * head * 0.6);
  cairo_stroke(cr);
  cairo_move_to(cr, x1, y1);
  cairo_line_to(cr, x1 - ux * head - uy * head * 0.5, y1 - uy * head + ux * head * 0.5);
  cairo_line_to(cr, x1 - ux * head + uy * head * 0.5, y1 - uy * head - ux * head * 0.5);
  cairo_close_path(cr);
  cairo_fill(cr);
  cairo_restore(cr);
}

}  // namespace render_internal
}  // namespace col::envsim
