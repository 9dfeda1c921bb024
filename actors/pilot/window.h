// PilotWindow: the SDL2 window a person flies in. It shows rendered frames,
// reads the keyboard and game controllers (opened as they are plugged in) into
// PilotControls, and reads its own pixels back for screenshots. SDL is
// initialised by Open and shut down by the destructor: one PilotWindow per
// process. Not thread-safe: the thread that opened it (SDL's event thread) only.
#pragma once

#include <memory>
#include <string>

#include "actors/pilot/controls.h"
#include "envsim/render/renderer.h"
#include "idl/base/status.h"

namespace col::pilot {

class PilotWindow {
 public:
  // Opens a `width` x `height` window. InvalidArgument naming the fix when there
  // is no display (no DISPLAY or WAYLAND_DISPLAY, or SDL cannot open one):
  // run `command` under xvfb-run, or `without_window` (what to do instead).
  static Result<std::unique_ptr<PilotWindow>> Open(
      const std::string& title, int width, int height,
      const std::string& command = "col-pilot record",
      const std::string& without_window = "draw episodes without a window with `col-env render`");
  ~PilotWindow();
  PilotWindow(const PilotWindow&) = delete;
  PilotWindow& operator=(const PilotWindow&) = delete;

  // Shows `frame` (scaled to the window if its size differs).
  Status Show(const envsim::Image& frame);
  // The window's pixels as last shown.
  Result<envsim::Image> Screenshot();
  // Drains the pending events: commands pressed since the last call, the keys
  // held and the first controller's sticks now. Closing the window is kQuit.
  PilotControls Poll();

  // Sets the window's title (who drives, for instance).
  void SetTitle(const std::string& title);
  // Resizes the window (col-pilot intervene opens it before it knows the environment).
  void Resize(int width, int height);

  // The first connected game controller's name ("" when none).
  std::string controller_name() const;

 private:
  struct Sdl;  // window, renderer, texture, controller; keeps SDL.h out of this header
  explicit PilotWindow(std::unique_ptr<Sdl> sdl);
  std::unique_ptr<Sdl> sdl_;
};

}  // namespace col::pilot
