#include "actors/pilot/window.h"

#include <SDL.h>

#include <cstdlib>
#include <vector>

namespace col::pilot {

struct PilotWindow::Sdl {
  SDL_Window* window = nullptr;
  SDL_Renderer* renderer = nullptr;
  SDL_Texture* texture = nullptr;
  SDL_GameController* controller = nullptr;
  int width = 0, height = 0;
  int texture_width = 0, texture_height = 0;

  ~Sdl() {
    if (controller) SDL_GameControllerClose(controller);
    if (texture) SDL_DestroyTexture(texture);
    if (renderer) SDL_DestroyRenderer(renderer);
    if (window) SDL_DestroyWindow(window);
    SDL_Quit();
  }

  void OpenFirstController() {
    if (controller) return;
    for (int i = 0; i < SDL_NumJoysticks(); ++i) {
      if (SDL_IsGameController(i) && (controller = SDL_GameControllerOpen(i)) != nullptr) return;
    }
  }
};

namespace {

Status NoDisplay(const std::string& why, const std::string& command,
                 const std::string& without_window) {
  return InvalidArgument("no display to open the pilot's window on (" + why +
                         "): run it under a virtual X server, e.g. `xvfb-run -a " + command +
                         " ...`, or " + without_window);
}

double StickAxis(SDL_GameController* c, SDL_GameControllerAxis axis, bool up_is_negative) {
  const double v = SDL_GameControllerGetAxis(c, axis) / 32767.0;
  return up_is_negative ? -v : v;
}

}  // namespace

PilotWindow::PilotWindow(std::unique_ptr<Sdl> sdl) : sdl_(std::move(sdl)) {}
PilotWindow::~PilotWindow() = default;

Result<std::unique_ptr<PilotWindow>> PilotWindow::Open(const std::string& title, int width,
                                                       int height, const std::string& command,
                                                       const std::string& without_window) {
  const char* driver = std::getenv("SDL_VIDEODRIVER");
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((driver == nullptr || *driver == '\0') && (display == nullptr || *display == '\0') &&
      (wayland == nullptr || *wayland == '\0')) {
    return NoDisplay("DISPLAY is not set", command, without_window);
  }
  // A controller keeps flying when the window loses the keyboard focus.
  SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
  if (SDL_Init(SDL_INIT_VIDEO | SDL_INIT_GAMECONTROLLER) != 0) {
    const std::string error = SDL_GetError();
    SDL_Quit();
    return NoDisplay("SDL: " + error, command, without_window);
  }
  auto sdl = std::make_unique<Sdl>();  // from here its destructor calls SDL_Quit
  sdl->width = width;
  sdl->height = height;
  sdl->window = SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED,
                                 width, height, SDL_WINDOW_SHOWN);
  if (sdl->window == nullptr)
    return NoDisplay(std::string("SDL: ") + SDL_GetError(), command, without_window);
  sdl->renderer = SDL_CreateRenderer(sdl->window, -1, 0);  // no vsync: the loop paces itself
  if (sdl->renderer == nullptr)
    sdl->renderer = SDL_CreateRenderer(sdl->window, -1, SDL_RENDERER_SOFTWARE);
  if (sdl->renderer == nullptr) {
    return Unavailable(std::string("SDL_CreateRenderer: ") + SDL_GetError());
  }
  sdl->OpenFirstController();
  return std::unique_ptr<PilotWindow>(new PilotWindow(std::move(sdl)));
}

Status PilotWindow::Show(const envsim::Image& frame) {
  Sdl& s = *sdl_;
  if (s.texture == nullptr || s.texture_width != frame.width || s.texture_height != frame.height) {
    if (s.texture) SDL_DestroyTexture(s.texture);
    s.texture = SDL_CreateTexture(s.renderer, SDL_PIXELFORMAT_RGB24, SDL_TEXTUREACCESS_STREAMING,
                                  frame.width, frame.height);
    if (s.texture == nullptr)
      return Unavailable(std::string("SDL_CreateTexture: ") + SDL_GetError());
    s.texture_width = frame.width;
    s.texture_height = frame.height;
  }
  if (SDL_UpdateTexture(s.texture, nullptr, frame.rgb.data(), frame.width * 3) != 0 ||
      SDL_RenderClear(s.renderer) != 0 ||
      SDL_RenderCopy(s.renderer, s.texture, nullptr, nullptr) != 0) {
    return Unavailable(std::string("SDL: drawing the frame: ") + SDL_GetError());
  }
  SDL_RenderPresent(s.renderer);
  return Status::Ok();
}

Result<envsim::Image> PilotWindow::Screenshot() {
  Sdl& s = *sdl_;
  int w = 0, h = 0;
  if (SDL_GetRendererOutputSize(s.renderer, &w, &h) != 0) {
    return Unavailable(std::string("SDL_GetRendererOutputSize: ") + SDL_GetError());
  }
  envsim::Image image{w, h, std::vector<uint8_t>(static_cast<size_t>(w) * h * 3)};
  // The back buffer still holds the last frame: redraw it, read it, then present.
  if (s.texture) SDL_RenderCopy(s.renderer, s.texture, nullptr, nullptr);
  if (SDL_RenderReadPixels(s.renderer, nullptr, SDL_PIXELFORMAT_RGB24, image.rgb.data(), w * 3) !=
      0) {
    return Unavailable(std::string("SDL_RenderReadPixels: ") + SDL_GetError());
  }
  SDL_RenderPresent(s.renderer);
  return image;
}

PilotControls PilotWindow::Poll() {
  Sdl& s = *sdl_;
  PilotControls c;
  SDL_Event e;
  while (SDL_PollEvent(&e)) {
    switch (e.type) {
      case SDL_QUIT:
        c.commands.push_back(Command::kQuit);
        break;
      case SDL_KEYDOWN:
        if (e.key.repeat) break;
        switch (e.key.keysym.sym) {
          case SDLK_SPACE:
            c.commands.push_back(Command::kStart);
            break;
          case SDLK_p:
            c.commands.push_back(Command::kPause);
            break;
          case SDLK_r:
            c.commands.push_back(Command::kRestart);
            break;
          case SDLK_BACKSPACE:
          case SDLK_DELETE:
            c.commands.push_back(Command::kDiscard);
            break;
          case SDLK_ESCAPE:
          case SDLK_q:
            c.commands.push_back(Command::kQuit);
            break;
          case SDLK_F12:
            c.commands.push_back(Command::kScreenshot);
            break;
          default:
            break;
        }
        break;
      case SDL_CONTROLLERDEVICEADDED:
        s.OpenFirstController();
        break;
      case SDL_CONTROLLERDEVICEREMOVED:
        if (s.controller && SDL_JoystickInstanceID(SDL_GameControllerGetJoystick(s.controller)) ==
                                e.cdevice.which) {
          SDL_GameControllerClose(s.controller);
          s.controller = nullptr;
          s.OpenFirstController();
        }
        break;
      case SDL_CONTROLLERBUTTONDOWN:
        switch (e.cbutton.button) {
          case SDL_CONTROLLER_BUTTON_A:
            c.commands.push_back(Command::kStart);
            break;
          case SDL_CONTROLLER_BUTTON_START:
            c.commands.push_back(Command::kPause);
            break;
          case SDL_CONTROLLER_BUTTON_Y:
            c.commands.push_back(Command::kRestart);
            break;
          case SDL_CONTROLLER_BUTTON_B:
            c.commands.push_back(Command::kDiscard);
            break;
          case SDL_CONTROLLER_BUTTON_BACK:
            c.commands.push_back(Command::kQuit);
            break;
          default:
            break;
        }
        break;
      default:
        break;
    }
  }
  const Uint8* k = SDL_GetKeyboardState(nullptr);
  c.keys.up = k[SDL_SCANCODE_UP];
  c.keys.down = k[SDL_SCANCODE_DOWN];
  c.keys.left = k[SDL_SCANCODE_LEFT];
  c.keys.right = k[SDL_SCANCODE_RIGHT];
  c.keys.w = k[SDL_SCANCODE_W];
  c.keys.a = k[SDL_SCANCODE_A];
  c.keys.s = k[SDL_SCANCODE_S];
  c.keys.d = k[SDL_SCANCODE_D];
  if (s.controller) {
    c.controller = true;
    c.sticks.left_x = StickAxis(s.controller, SDL_CONTROLLER_AXIS_LEFTX, false);
    c.sticks.left_y = StickAxis(s.controller, SDL_CONTROLLER_AXIS_LEFTY, true);
    c.sticks.right_x = StickAxis(s.controller, SDL_CONTROLLER_AXIS_RIGHTX, false);
    c.sticks.right_y = StickAxis(s.controller, SDL_CONTROLLER_AXIS_RIGHTY, true);
  }
  return c;
}

void PilotWindow::SetTitle(const std::string& title) {
  SDL_SetWindowTitle(sdl_->window, title.c_str());
}

void PilotWindow::Resize(int width, int height) {
  if (width == sdl_->width && height == sdl_->height) return;
  SDL_SetWindowSize(sdl_->window, width, height);
  sdl_->width = width;
  sdl_->height = height;
}

std::string PilotWindow::controller_name() const {
  if (sdl_->controller == nullptr) return "";
  const char* name = SDL_GameControllerName(sdl_->controller);
  return name ? name : "unnamed controller";
}

}  // namespace col::pilot
