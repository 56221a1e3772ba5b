#include "poise/render/offscreen.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>

#include "poise/render/png.hpp"

namespace poise::render {
namespace {

std::string egl_error_text(const char* what) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(eglGetError()));
  return std::string("EGL: ") + what + " failed (error " + code + ")";
}

// One display for the process, initialised on first use and never terminated: eglTerminate
// would invalidate every other renderer's context too.
EGLDisplay shared_display() {
  static std::once_flag once;
  static EGLDisplay display = EGL_NO_DISPLAY;
  static std::string failure;
  std::call_once(once, [] {
    // Mesa's surfaceless platform renders without any X/Wayland server.
    const auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    EGLDisplay candidate = EGL_NO_DISPLAY;
    if (get_platform_display != nullptr) {
      candidate = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    }
    if (candidate == EGL_NO_DISPLAY)
      candidate = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (candidate == EGL_NO_DISPLAY) {
      failure = "EGL: no display (neither the Mesa surfaceless platform nor the default one)";
      return;
    }
    EGLint major = 0;
    EGLint minor = 0;
    if (eglInitialize(candidate, &major, &minor) != EGL_TRUE) {
      failure = egl_error_text("eglInitialize");
      return;
    }
    display = candidate;
  });
  if (display == EGL_NO_DISPLAY)
    throw EglUnavailable(failure);
  return display;
}

int font_scale_for(int height) {
  return height >= 900 ? mjFONTSCALE_150 : mjFONTSCALE_100;
}

}  // namespace

EglContext::EglContext() {
  EGLDisplay display = shared_display();
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE,
                                      EGL_PBUFFER_BIT,
                                      EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_BIT,
                                      EGL_RED_SIZE,
                                      8,
                                      EGL_GREEN_SIZE,
                                      8,
                                      EGL_BLUE_SIZE,
                                      8,
                                      EGL_DEPTH_SIZE,
                                      24,
                                      EGL_NONE};
  EGLConfig config = nullptr;
  EGLint config_count = 0;
  if (eglChooseConfig(display, config_attributes, &config, 1, &config_count) != EGL_TRUE ||
      config_count < 1) {
    throw EglUnavailable(
        egl_error_text("eglChooseConfig (pbuffer, desktop OpenGL, RGB8, depth 24)"));
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE)
    throw EglUnavailable(egl_error_text("eglBindAPI"));
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
  if (context == EGL_NO_CONTEXT)
    throw EglUnavailable(egl_error_text("eglCreateContext"));
  display_ = display;
  context_ = context;
  make_current();
}

EglContext::~EglContext() {
  if (context_ == nullptr)
    return;
  if (eglGetCurrentContext() == context_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  eglDestroyContext(display_, context_);
}

void EglContext::make_current() const {
  if (eglGetCurrentContext() == context_)
    return;
  if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
    throw std::runtime_error(egl_error_text("eglMakeCurrent (surfaceless)"));
  }
}

void draw_scene(Scene& scene, const mjrContext& context, mjrRect viewport,
                const std::string& status_line) {
  mjr_render(viewport, scene.mjv_scene(), &context);
  if (!status_line.empty()) {
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, status_line.c_str(), nullptr, &context);
  }
}

OffscreenRenderer::OffscreenRenderer(const mjModel* model, int width, int height,
                                     SceneOptions options)
    : width_(width), height_(height), scene_(model, options) {
  constexpr int kMaxSide = 8192;
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide) {
    throw std::invalid_argument("OffscreenRenderer: width and height must be in 1.." +
                                std::to_string(kMaxSide) + ", got " + std::to_string(width) + "x" +
                                std::to_string(height));
  }
  egl_ = std::make_unique<EglContext>();
  // The offscreen framebuffer takes its size from the model's visual/global; size it for us on
  // a private copy instead of asking the model author to.
  mjModel* sized = mj_copyModel(nullptr, model);
  if (sized == nullptr)
    throw std::runtime_error("OffscreenRenderer: mj_copyModel failed");
  sized->vis.global.offwidth = width;
  sized->vis.global.offheight = height;
  mjr_defaultContext(&context_);
  mjr_makeContext(sized, &context_, font_scale_for(height));
  mj_deleteModel(sized);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  if (context_.currentBuffer != mjFB_OFFSCREEN) {
    mjr_freeContext(&context_);
    throw EglUnavailable("OffscreenRenderer: the OpenGL context has no offscreen framebuffer");
  }
  const auto bytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3;
  rgb_bottom_up_.resize(bytes);
  rgb_top_down_.resize(bytes);
}

OffscreenRenderer::~OffscreenRenderer() {
  egl_->make_current();
  mjr_freeContext(&context_);
}

const std::vector<std::uint8_t>& OffscreenRenderer::render(const mjData* data,
                                                           const Overlay& overlay,
                                                           const Camera& camera) {
  egl_->make_current();
  scene_.update(data, overlay, camera);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  const mjrRect viewport{0, 0, width_, height_};
  draw_scene(scene_, context_, viewport, overlay.status_line);
  mjr_readPixels(rgb_bottom_up_.data(), nullptr, viewport, &context_);
  // OpenGL rows are bottom-up; images and video want top-down.
  const std::size_t row_bytes = static_cast<std::size_t>(width_) * 3;
  for (int row = 0; row < height_; ++row) {
    std::memcpy(rgb_top_down_.data() + static_cast<std::size_t>(row) * row_bytes,
                rgb_bottom_up_.data() + static_cast<std::size_t>(height_ - 1 - row) * row_bytes,
                row_bytes);
  }
  return rgb_top_down_;
}

void OffscreenRenderer::write_png(const std::filesystem::path& path) const {
  render::write_png(path, rgb_top_down_, width_, height_);
}

}  // namespace poise::render
