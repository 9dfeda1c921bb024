#include "envsim/render/quadrotor_renderer.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "envsim/quadrotor.h"
#include "envsim/render/cairo_canvas.h"

namespace col::envsim {
namespace {

using render_internal::CairoCanvas;
using render_internal::DrawArrow;
using render_internal::DrawText;
using render_internal::Rgb;
using render_internal::SetColor;

constexpr Rgb kGrass{0.30, 0.42, 0.28};
constexpr Rgb kGrid{0.36, 0.49, 0.34};
constexpr Rgb kPad{0.22, 0.22, 0.24};
constexpr Rgb kPadRing{0.95, 0.85, 0.10};
constexpr Rgb kPadMark{1, 1, 1};
constexpr Rgb kSky{0.62, 0.80, 0.95};
constexpr Rgb kSoil{0.45, 0.36, 0.25};
constexpr Rgb kFrame{0.10, 0.10, 0.12};
constexpr Rgb kFront{0.90, 0.15, 0.10};
constexpr Rgb kRear{0.95, 0.95, 0.95};
constexpr Rgb kGust{0.10, 0.85, 1.00};
constexpr Rgb kDetect{0.10, 1.00, 0.25};
constexpr Rgb kMissing{1.00, 0.25, 0.20};
constexpr Rgb kLabel{1, 1, 1};
constexpr Rgb kDarkLabel{0.1, 0.1, 0.1};
constexpr Rgb kHudBack{0.08, 0.08, 0.10};
constexpr double kArm = 0.177;         // rotor centres at (+-kArm, +-kArm) in the body frame, m
constexpr double kRotorRadius = 0.10;  // m
constexpr double kGustPixelsPerMps = 60;
constexpr double kSideGlyphScale = 2.5;

// The pad's "H": two legs along world y and the crossbar, segments in metres.
constexpr double kPadH[3][4] = {
    {-0.25, -0.35, -0.25, 0.35}, {0.25, -0.35, 0.25, 0.35}, {-0.25, 0, 0.25, 0}};

// The body axes in the world frame: R = Rz(yaw) Ry(pitch) Rx(roll), columns x and y.
struct BodyAxes {
  double x[3], y[3];
  explicit BodyAxes(const QuadrotorState& s) {
    const double cr = std::cos(s.roll), sr = std::sin(s.roll);
    const double cp = std::cos(s.pitch), sp = std::sin(s.pitch);
    const double cy = std::cos(s.yaw), sy = std::sin(s.yaw);
    x[0] = cy * cp, x[1] = sy * cp, x[2] = -sp;
    y[0] = cy * sp * sr - sy * cr, y[1] = sy * sp * sr + cy * cr, y[2] = cp * sr;
  }
};

// The gust's lateral part as a world-frame velocity (m/s), as the env applies it.
void GustVelocity(const QuadrotorConfig& c, const QuadrotorGust& g, double yaw, double* vx,
                  double* vy) {
  const double fwd = c.lateral_speed * g.value[1], left = c.lateral_speed * g.value[0];
  *vx = std::cos(yaw) * fwd - std::sin(yaw) * left;
  *vy = std::sin(yaw) * fwd + std::cos(yaw) * left;
}

void Clip(cairo_t* cr, double x, double y, double w, double h) {
  cairo_reset_clip(cr);
  cairo_new_path(cr);
  cairo_rectangle(cr, x, y, w, h);
  cairo_clip(cr);
}

void DrawTopView(cairo_t* cr, const QuadrotorConfig& c, const QuadrotorState& s,
                 const QuadrotorGust& gust) {
  const double size = kQuadrotorTopViewSize, k = kQuadrotorTopPixelsPerMetre;
  Clip(cr, 0, 0, size, size);
  SetColor(cr, kGrass);
  cairo_paint(cr);
  cairo_save(cr);
  cairo_translate(cr, size / 2, size / 2);
  cairo_scale(cr, k, -k);  // world metres, y up
  const double half = size / 2 / k;
  SetColor(cr, kGrid);
  cairo_set_line_width(cr, 1 / k);
  for (int i = -static_cast<int>(half); i <= static_cast<int>(half); ++i) {
    cairo_move_to(cr, i, -half);
    cairo_line_to(cr, i, half);
    cairo_move_to(cr, -half, i);
    cairo_line_to(cr, half, i);
  }
  cairo_stroke(cr);
  cairo_new_path(cr);
  cairo_arc(cr, 0, 0, c.pad_radius, 0, 2 * M_PI);
  SetColor(cr, kPad);
  cairo_fill_preserve(cr);
  SetColor(cr, kPadRing);
  cairo_set_line_width(cr, 3 / k);
  cairo_stroke(cr);
  SetColor(cr, kPadMark);
  cairo_set_line_width(cr, 4 / k);
  for (const auto& seg : kPadH) {
    cairo_move_to(cr, seg[0], seg[1]);
    cairo_line_to(cr, seg[2], seg[3]);
  }
  cairo_stroke(cr);

  // The vehicle as seen from above (at its yaw; tilt is left to the side view).
  cairo_translate(cr, s.pos[0], s.pos[1]);
  cairo_rotate(cr, s.yaw);
  cairo_set_line_width(cr, 3 / k);
  SetColor(cr, kFrame);
  cairo_move_to(cr, -kArm, -kArm);
  cairo_line_to(cr, kArm, kArm);
  cairo_move_to(cr, -kArm, kArm);
  cairo_line_to(cr, kArm, -kArm);
  cairo_stroke(cr);
  for (const double bx : {kArm, -kArm}) {
    for (const double by : {kArm, -kArm}) {
      cairo_new_path(cr);
      cairo_arc(cr, bx, by, kRotorRadius, 0, 2 * M_PI);
      SetColor(cr, bx > 0 ? kFront : kRear);
      cairo_fill_preserve(cr);
      SetColor(cr, kFrame);
      cairo_set_line_width(cr, 1.5 / k);
      cairo_stroke(cr);
    }
  }
  cairo_restore(cr);

  const double px = size / 2 + k * s.pos[0], py = size / 2 - k * s.pos[1];
  char text[96];
  std::snprintf(text, sizeof text, "z %.2f m", s.pos[2]);
  DrawText(cr, px + 22, py + 26, 11, kLabel, text);
  if (gust.active) {
    double vx, vy;
    GustVelocity(c, gust, s.yaw, &vx, &vy);
    DrawArrow(cr, px, py, px + kGustPixelsPerMps * vx, py - kGustPixelsPerMps * vy, 9, 2.5, kGust);
    std::snprintf(text, sizeof text, "wind gust %.2f m/s  climb %+.2f  yaw %+.2f",
                  std::hypot(vx, vy), gust.value[2], gust.value[3]);
    DrawText(cr, 8, 36, 11, kGust, text);
  } else {
    DrawText(cr, 8, 36, 11, kLabel, "no gust");
  }
  DrawText(cr, 8, 18, 12, kLabel, "top view (x right, y up), 1 m grid");
}

void DrawSideView(cairo_t* cr, const QuadrotorConfig& c, const QuadrotorState& s, double setpoint,
                  const QuadrotorGust& gust) {
  const double x0 = kQuadrotorSideX, y0 = kQuadrotorSideY;
  const double w = kQuadrotorSideWidth, h = kQuadrotorSideHeight;
  const double k = kQuadrotorSidePixelsPerMetre, ground = y0 + kQuadrotorSideGroundY;
  Clip(cr, x0, y0, w, h);
  SetColor(cr, kSky);
  cairo_paint(cr);
  cairo_rectangle(cr, x0, ground, w, h);
  SetColor(cr, kSoil);
  cairo_fill(cr);
  const auto X = [&](double x) { return x0 + w / 2 + k * x; };
  const auto Z = [&](double z) { return ground - k * z; };
  cairo_set_line_width(cr, 4);
  SetColor(cr, kPadRing);
  cairo_move_to(cr, X(-c.pad_radius), ground - 2);
  cairo_line_to(cr, X(c.pad_radius), ground - 2);
  cairo_stroke(cr);
  const double dash[] = {6, 4};
  cairo_set_dash(cr, dash, 2, 0);
  cairo_set_line_width(cr, 1);
  SetColor(cr, kMissing);
  cairo_move_to(cr, x0, Z(c.ceiling));
  cairo_line_to(cr, x0 + w, Z(c.ceiling));
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);

  // Altitude set-point: a tick on the left edge.
  SetColor(cr, kFrame);
  cairo_move_to(cr, x0, Z(setpoint) - 5);
  cairo_line_to(cr, x0 + 9, Z(setpoint));
  cairo_line_to(cr, x0, Z(setpoint) + 5);
  cairo_close_path(cr);
  cairo_fill(cr);

  // The vehicle: its arms projected on the x-z plane show the tilt, drawn
  // kSideGlyphScale times its size so the tilt is visible at this scale.
  const BodyAxes axes(s);
  const double cx = X(s.pos[0]), cz = Z(s.pos[2] + 0.08);
  cairo_set_line_width(cr, 3);
  for (const double bx : {kArm, -kArm}) {
    for (const double by : {kArm, -kArm}) {
      const double ex = bx * axes.x[0] + by * axes.y[0], ez = bx * axes.x[2] + by * axes.y[2];
      SetColor(cr, kFrame);
      cairo_move_to(cr, cx, cz);
      const double g = k * kSideGlyphScale;
      cairo_line_to(cr, cx + g * ex, cz - g * ez);
      cairo_stroke(cr);
      cairo_new_path(cr);
      cairo_arc(cr, cx + g * ex, cz - g * ez, 3.5, 0, 2 * M_PI);
      SetColor(cr, bx > 0 ? kFront : kRear);
      cairo_fill(cr);
    }
  }
  if (gust.active) {
    double vx, vy;
    GustVelocity(c, gust, s.yaw, &vx, &vy);
    const double vz = c.altitude_step / c.dt * gust.value[2];
    DrawArrow(cr, cx, cz, cx + 30 * vx, cz - 30 * vz, 7, 2, kGust);
  }
  char text[96];
  std::snprintf(text, sizeof text, "side view (x, z)  z %.2f m  vz %+.2f m/s", s.pos[2], s.vel[2]);
  DrawText(cr, x0 + 6, y0 + 24, 10, kDarkLabel, text);
  DrawText(cr, x0 + w - 60, Z(c.ceiling) + 12, 9, kMissing, "ceiling");
}

// A ground point (gx, gy, 0) in the camera image; false when behind the camera.
bool ToImage(const PinholeCamera& cam, const QuadrotorConfig& c, const QuadrotorState& s,
             const PinholeCamera::Attitude& a, double gx, double gy, double* u, double* v) {
  const PinholeCamera::PadView p =
      cam.Project(gx - s.pos[0], gy - s.pos[1], -(s.pos[2] + c.camera_height), a, 1.0);
  if (p.radius <= 0) return false;  // Project leaves it 0 behind the camera
  *u = p.cx;
  *v = p.cy;
  return true;
}

void DrawCameraView(cairo_t* cr, const QuadrotorConfig& c, const QuadrotorState& s) {
  const PinholeCamera& cam = c.camera;
  const double x0 = kQuadrotorCameraX, y0 = kQuadrotorCameraY;
  Clip(cr, x0, y0, 320, 240);
  cairo_save(cr);
  cairo_translate(cr, x0, y0);
  cairo_scale(cr, 320.0 / cam.width, 240.0 / cam.height);  // the camera's own pixels
  SetColor(cr, kGrass);
  cairo_paint(cr);
  const PinholeCamera::Attitude a = PinholeCamera::Attitude::From(s.roll, s.pitch, s.yaw);
  // A polyline through ground points, broken where a point is behind the camera.
  const auto ground_line = [&](double ax, double ay, double bx, double by, int n) {
    bool drawing = false;
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      double u = 0, v = 0;
      if (ToImage(cam, c, s, a, ax + (bx - ax) * t, ay + (by - ay) * t, &u, &v)) {
        drawing ? cairo_line_to(cr, u, v) : cairo_move_to(cr, u, v);
        drawing = true;
      } else {
        drawing = false;
      }
    }
  };
  SetColor(cr, kGrid);
  cairo_set_line_width(cr, 1);
  for (int i = -12; i <= 12; ++i) {
    ground_line(i, -12, i, 12, 48);
    ground_line(-12, i, 12, i, 48);
  }
  cairo_stroke(cr);
  cairo_new_path(cr);
  bool whole = true;
  for (int i = 0; i < 64 && whole; ++i) {
    const double t = 2 * M_PI * i / 64;
    double u = 0, v = 0;
    whole = ToImage(cam, c, s, a, c.pad_radius * std::cos(t), c.pad_radius * std::sin(t), &u, &v);
    cairo_line_to(cr, u, v);
  }
  if (whole) {
    cairo_close_path(cr);
    SetColor(cr, kPad);
    cairo_fill_preserve(cr);
    SetColor(cr, kPadRing);
    cairo_set_line_width(cr, 2);
    cairo_stroke(cr);
    SetColor(cr, kPadMark);
    cairo_set_line_width(cr, 3);
    for (const auto& seg : kPadH) ground_line(seg[0], seg[1], seg[2], seg[3], 4);
    cairo_stroke(cr);
  }
  cairo_new_path(cr);

  // What the agent observes: the detected pad centre and radius.
  const PinholeCamera::PadView view =
      cam.Project(-s.pos[0], -s.pos[1], -(s.pos[2] + c.camera_height), a, c.pad_radius);
  char text[96];
  if (view.seen) {
    SetColor(cr, kDetect);
    cairo_set_line_width(cr, 1.5);
    cairo_arc(cr, view.cx, view.cy, view.radius, 0, 2 * M_PI);
    cairo_stroke(cr);
    cairo_move_to(cr, view.cx - 8, view.cy);
    cairo_line_to(cr, view.cx + 8, view.cy);
    cairo_move_to(cr, view.cx, view.cy - 8);
    cairo_line_to(cr, view.cx, view.cy + 8);
    cairo_stroke(cr);
    std::snprintf(text, sizeof text, "pad (%.0f, %.0f) r %.0f px", view.cx, view.cy, view.radius);
  } else {
    std::snprintf(text, sizeof text, "pad not seen");
  }
  cairo_restore(cr);
  DrawText(cr, x0 + 6, y0 + 14, 10, kLabel, "downward camera 320x240");
  DrawText(cr, x0 + 6, y0 + 232, 11, view.seen ? kDetect : kMissing, text);
}

}  // namespace

QuadrotorRenderer::QuadrotorRenderer()
    : canvas_(std::make_unique<CairoCanvas>(kQuadrotorFrameWidth, kQuadrotorFrameHeight)) {}

QuadrotorRenderer::~QuadrotorRenderer() = default;

Status QuadrotorRenderer::Render(const Environment& env, const HeadsUp& hud, Image* image) {
  const auto* quad = dynamic_cast<const QuadrotorLanding*>(&env);
  if (quad == nullptr) {
    return InvalidArgument("QuadrotorRenderer cannot draw environment " + env.spec().name);
  }
  const QuadrotorConfig& c = quad->config();
  const QuadrotorState s = quad->state();
  cairo_t* cr = canvas_->cr();
  cairo_reset_clip(cr);
  cairo_identity_matrix(cr);
  DrawTopView(cr, c, s, quad->gust());
  DrawSideView(cr, c, s, quad->altitude_setpoint(), quad->gust());
  DrawCameraView(cr, c, s);
  Clip(cr, 0, kQuadrotorTopViewSize, kQuadrotorFrameWidth,
       kQuadrotorFrameHeight - kQuadrotorTopViewSize);
  SetColor(cr, kHudBack);
  cairo_paint(cr);
  DrawText(cr, 6, kQuadrotorFrameHeight - 6, 12, kLabel, HeadsUpText(hud));
  cairo_reset_clip(cr);
  // Separators between the views.
  SetColor(cr, kFrame);
  cairo_set_line_width(cr, 2);
  cairo_move_to(cr, kQuadrotorTopViewSize, 0);
  cairo_line_to(cr, kQuadrotorTopViewSize, kQuadrotorTopViewSize);
  cairo_move_to(cr, kQuadrotorCameraX, kQuadrotorCameraY);
  cairo_line_to(cr, kQuadrotorFrameWidth, kQuadrotorCameraY);
  cairo_stroke(cr);
  canvas_->CopyTo(image);
  return Status::Ok();
}

}  // namespace col::envsim
