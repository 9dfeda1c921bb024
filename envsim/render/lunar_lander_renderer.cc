#include "envsim/render/lunar_lander_renderer.h"

#include <algorithm>
#include <cmath>

#include "envsim/lunar_lander.h"
#include "envsim/render/cairo_canvas.h"

namespace col::envsim {
namespace {

using render_internal::CairoCanvas;
using render_internal::DrawText;
using render_internal::PolygonPath;
using render_internal::Rgb;
using render_internal::SetColor;

// gym 0.21's lunar_lander.py: sizes in viewport pixels, colours as it sets them.
constexpr double kScale = kLanderPixelsPerMetre;
constexpr double kW = kLanderViewportWidth / kScale;
constexpr double kH = kLanderViewportHeight / kScale;
constexpr double kHelipadY = kH / 4;
constexpr int kChunks = 11;
constexpr double kLanderPoly[6][2] = {{-14, 17}, {-17, 0}, {-17, -10},
                                      {17, -10}, {17, 0},  {14, 17}};
constexpr double kLegW = 2, kLegH = 8;
constexpr double kSideEngineHeight = 14, kSideEngineAway = 12;
constexpr Rgb kSky{0, 0, 0};
constexpr Rgb kGround{1, 1, 1};
constexpr Rgb kBodyFill{0.5, 0.4, 0.9};
constexpr Rgb kBodyOutline{0.3, 0.3, 0.5};
constexpr Rgb kFlagPole{1, 1, 1};
constexpr Rgb kFlag{0.8, 0.8, 0};
constexpr Rgb kHudText{0.15, 0.15, 0.15};

// gym's particle colour for a time-to-live `ttl` (1 when born at full power).
Rgb ParticleColor(double ttl) {
  return {std::clamp(0.2 + ttl, 0.2, 1.0), std::max(0.2, 0.5 * ttl), std::max(0.2, 0.5 * ttl)};
}

// A pose: body origin and angle, to map body-local pixels to world metres.
struct Pose {
  double x, y, angle;
  void Apply(double lx_px, double ly_px, double* wx, double* wy) const {
    const double c = std::cos(angle), s = std::sin(angle);
    *wx = x + (c * lx_px - s * ly_px) / kScale;
    *wy = y + (s * lx_px + c * ly_px) / kScale;
  }
};

// Fills and outlines the polygon `local` (body pixels) at `pose`, as gym draws a fixture.
void DrawFixture(cairo_t* cr, const Pose& pose, const double (*local)[2], int n) {
  double world[8][2];
  for (int i = 0; i < n; ++i) pose.Apply(local[i][0], local[i][1], &world[i][0], &world[i][1]);
  PolygonPath(cr, world, n);
  SetColor(cr, kBodyFill);
  cairo_fill_preserve(cr);
  SetColor(cr, kBodyOutline);
  cairo_set_line_width(cr, 2 / kScale);
  cairo_stroke(cr);
}

// A flame from world point (x, y) along unit direction (dx, dy): a cone `length`
// pixels long and a trail of fading particles behind it.
void DrawFlame(cairo_t* cr, double x, double y, double dx, double dy, double power, double length,
               double half_width) {
  const double px = -dy, py = dx;  // perpendicular
  const double l = length / kScale, w = half_width / kScale;
  const double cone[3][2] = {
      {x + px * w, y + py * w}, {x - px * w, y - py * w}, {x + dx * l, y + dy * l}};
  PolygonPath(cr, cone, 3);
  SetColor(cr, ParticleColor(power));
  cairo_fill(cr);
  for (int k = 1; k <= 3; ++k) {
    const double d = l * (1.0 + 0.35 * k);
    cairo_new_path(cr);
    cairo_arc(cr, x + dx * d, y + dy * d, 2 / kScale, 0, 2 * M_PI);
    SetColor(cr, ParticleColor(power - 0.15 * k));
    cairo_fill(cr);
  }
}

}  // namespace

LunarLanderRenderer::LunarLanderRenderer()
    : canvas_(std::make_unique<CairoCanvas>(kLanderViewportWidth, kLanderViewportHeight)) {}

LunarLanderRenderer::~LunarLanderRenderer() = default;

Status LunarLanderRenderer::Render(const Environment& env, const HeadsUp& hud, Image* image) {
  const auto* lander = dynamic_cast<const LunarLander*>(&env);
  if (lander == nullptr) {
    return InvalidArgument("LunarLanderRenderer cannot draw environment " + env.spec().name);
  }
  const LunarLanderState st = lander->state();
  const LunarLanderResetInfo& reset = lander->reset_info();
  cairo_t* cr = canvas_->cr();
  cairo_identity_matrix(cr);
  SetColor(cr, kGround);
  cairo_paint(cr);
  // World metres, y up, as gym's viewer.set_bounds(0, W, 0, H).
  cairo_translate(cr, 0, kLanderViewportHeight);
  cairo_scale(cr, kScale, -kScale);

  // The sky: one polygon per terrain chunk, from the surface up to H.
  SetColor(cr, kSky);
  for (int i = 0; i + 1 < kChunks; ++i) {
    const double x1 = kW / (kChunks - 1) * i, x2 = kW / (kChunks - 1) * (i + 1);
    const double poly[4][2] = {
        {x1, reset.smooth_y[i]}, {x2, reset.smooth_y[i + 1]}, {x2, kH}, {x1, kH}};
    PolygonPath(cr, poly, 4);
    cairo_fill(cr);
  }

  // Flames first: gym draws its particles under the lander.
  const Pose body{st.lander_x, st.lander_y, st.lander_angle};
  if (hud.action.size() == 2) {
    const double a0 = std::clamp(hud.action[0], -1.0f, 1.0f);
    const double a1 = std::clamp(hud.action[1], -1.0f, 1.0f);
    const double sa = std::sin(st.lander_angle), ca = std::cos(st.lander_angle);
    if (a0 > 0.0) {  // main engine: 50 % to 100 % power, out of the bottom
      const double power = (a0 + 1.0) * 0.5;
      double x, y;
      body.Apply(0, -4, &x, &y);
      DrawFlame(cr, x, y, sa, -ca, power, 6 + 22 * power, 5);
    }
    if (std::fabs(a1) > 0.5) {  // side engines, where gym spawns their particles
      const double direction = a1 > 0 ? 1.0 : -1.0;
      const double power = std::clamp(std::fabs(a1), 0.5, 1.0);
      const double q = direction * kSideEngineAway / kScale;
      const double x = st.lander_x - q * ca - sa * 17 / kScale;
      const double y = st.lander_y - q * sa + ca * kSideEngineHeight / kScale;
      DrawFlame(cr, x, y, -direction * ca, -direction * sa, power, 4 + 10 * power, 3);
    }
  }

  DrawFixture(cr, body, kLanderPoly, 6);
  const double leg_box[4][2] = {{-kLegW, -kLegH}, {kLegW, -kLegH}, {kLegW, kLegH}, {-kLegW, kLegH}};
  for (int i = 0; i < 2; ++i) {
    DrawFixture(cr, Pose{st.leg_x[i], st.leg_y[i], st.leg_angle[i]}, leg_box, 4);
  }

  // The pad's flags at helipad_x1 and helipad_x2.
  for (const double x :
       {kW / (kChunks - 1) * (kChunks / 2 - 1), kW / (kChunks - 1) * (kChunks / 2 + 1)}) {
    const double y1 = kHelipadY, y2 = y1 + 50 / kScale;
    cairo_new_path(cr);
    cairo_move_to(cr, x, y1);
    cairo_line_to(cr, x, y2);
    SetColor(cr, kFlagPole);
    cairo_set_line_width(cr, 1 / kScale);
    cairo_stroke(cr);
    const double flag[3][2] = {{x, y2}, {x, y2 - 10 / kScale}, {x + 25 / kScale, y2 - 5 / kScale}};
    PolygonPath(cr, flag, 3);
    SetColor(cr, kFlag);
    cairo_fill(cr);
  }

  // The heads-up line, on the ground along the bottom.
  cairo_identity_matrix(cr);
  DrawText(cr, 4, kLanderViewportHeight - 4, 11, kHudText, HeadsUpText(hud));
  canvas_->CopyTo(image);
  return Status::Ok();
}

}  // namespace col::envsim
