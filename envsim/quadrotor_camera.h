// The quadrotor's downward pinhole camera: projects the landing-pad centre into
// pixels and back-projects a pixel onto the ground. Plain value types and pure
// functions: safe for concurrent use.
//
// Frames (see docs/envsim_quadrotor.md): world x, y horizontal and z up, pad
// centre at the origin; body frame x forward, y left, z up, reached from the
// world by yaw about z, then pitch about y, then roll about x
// (R = Rz(yaw) Ry(pitch) Rx(roll), body to world). The camera looks along -z
// of the body; the image top points along body +x, image right along body -y;
// pixel (0, 0) is the top-left corner.
#pragma once

#include <cmath>

namespace col::envsim {

// Intrinsics of the pinhole camera.
struct PinholeCamera {
  int width = 320;          // image width, pixels
  int height = 240;         // image height, pixels
  double focal_px = 160.0;  // focal length, pixels (320 px over a 90 deg horizontal FOV)

  // The camera's view of the pad: centre (cx, cy) and radius, pixels.
  struct PadView {
    bool seen = false;  // false: the pad centre is outside the image (or behind the camera)
    double cx = 0.0, cy = 0.0, radius = 0.0;
  };

  // Sines and cosines of an attitude, so a step computes them once.
  struct Attitude {
    double cr = 1, sr = 0;  // roll
    double cp = 1, sp = 0;  // pitch
    double cy = 1, sy = 0;  // yaw
    static Attitude From(double roll, double pitch, double yaw) {
      return {std::cos(roll),  std::sin(roll), std::cos(pitch),
              std::sin(pitch), std::cos(yaw),  std::sin(yaw)};
    }
  };

  // Projects the pad, `rel_world` = pad centre minus camera position (world
  // frame, metres), of radius `pad_radius` metres. The radius is the on-axis
  // approximation focal * pad_radius / depth (it ignores the ellipse that a
  // tilted view makes: tilts stay below 35 deg).
  PadView Project(double rx, double ry, double rz, const Attitude& a, double pad_radius) const {
    // World to body: R^T = Rx(-roll) Ry(-pitch) Rz(-yaw).
    const double x1 = a.cy * rx + a.sy * ry;  // yaw frame
    const double y1 = -a.sy * rx + a.cy * ry;
    const double z1 = rz;
    const double x2 = a.cp * x1 - a.sp * z1;  // undo pitch
    const double z2 = a.sp * x1 + a.cp * z1;
    const double y3 = a.cr * y1 + a.sr * z2;  // undo roll
    const double z3 = -a.sr * y1 + a.cr * z2;
    PadView v;
    const double depth = -z3;
    if (depth <= 1e-6) return v;
    v.cx = 0.5 * width - focal_px * y3 / depth;
    v.cy = 0.5 * height - focal_px * x2 / depth;
    v.radius = focal_px * pad_radius / depth;
    v.seen = v.cx >= 0.0 && v.cx < width && v.cy >= 0.0 && v.cy < height;
    return v;
  }

  // Where the ray through pixel (cx, cy) meets the ground, as a horizontal offset
  // (forward, left) in the yaw frame, metres, for a camera `height_above_ground`
  // metres up with roll and pitch `a` (yaw is not needed). False when the ray
  // does not point below the horizon.
  bool BackProject(double cx, double cy, const Attitude& a, double height_above_ground,
                   double* forward, double* left) const {
    const double bx = -(cy - 0.5 * height) / focal_px;  // body ray, z = -1
    const double by = -(cx - 0.5 * width) / focal_px;
    const double bz = -1.0;
    const double y1 = a.cr * by - a.sr * bz;  // apply roll
    const double z1 = a.sr * by + a.cr * bz;
    const double x2 = a.cp * bx + a.sp * z1;  // apply pitch
    const double z2 = -a.sp * bx + a.cp * z1;
    if (z2 >= -1e-6) return false;
    const double t = height_above_ground / -z2;
    *forward = t * x2;
    *left = t * y1;
    return true;
  }
};

}  // namespace col::envsim
