// Headless OpenGL 4.5 core contexts through EGL (no window system). GPU machines expose their GPUs
// through the device platform (EGL_EXT_platform_device); Mesa machines without a GPU give llvmpipe
// through EGL_PLATFORM_SURFACELESS_MESA (and as a "software" device). We try them in that order and
// report every failure, so a user knows what to install.
#include <dlfcn.h>
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "aer/error.hpp"
#include "aer/render.hpp"

namespace aer {

namespace {

constexpr const char* kInstallHint =
    "install an OpenGL 4.5 driver with EGL: on Debian/Ubuntu `apt-get install libegl1 libegl-mesa0 "
    "libgl1-mesa-dri` (Mesa llvmpipe on the CPU) or the GPU vendor's driver with its EGL library";

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

std::string eglErrorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default:
      return "EGL error " + std::to_string(e);
  }
}

// EGL displays are per-process singletons and eglTerminate destroys every context on them, so
// contexts count their display's users and the last one terminates it.
std::mutex& displayMutex() {
  static std::mutex m;
  return m;
}
std::map<EGLDisplay, int>& displayUsers() {
  static std::map<EGLDisplay, int> users;
  return users;
}

class EglContext final : public GlContext {
 public:
  EglContext(EGLDisplay display, EGLContext context, std::string description)
      : display_(display), context_(context), description_(std::move(description)) {}
  ~EglContext() override {
    if (eglGetCurrentContext() == context_)
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    std::lock_guard lock(displayMutex());
    if (--displayUsers()[display_] == 0) {
      displayUsers().erase(display_);
      eglTerminate(display_);
    }
  }
  void makeCurrent() override {
    if (eglGetCurrentContext() == context_) return;
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      throw Error("cannot make the EGL context current: " + eglErrorName(eglGetError()));
    }
  }
  std::string description() const override { return description_; }

 private:
  EGLDisplay display_;
  EGLContext context_;
  std::string description_;
};

// Initialises display, creates a 4.5 core context and makes it current. On failure appends the
// reason to `why` and returns null (the display is terminated unless someone else uses it).
std::unique_ptr<GlContext> tryDisplay(EGLDisplay display, const std::string& label,
                                      std::string& why) {
  if (display == EGL_NO_DISPLAY) {
    why += "\n  " + label + ": no display";
    return nullptr;
  }
  std::unique_lock lock(displayMutex());
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) {
    why += "\n  " + label + ": eglInitialize failed (" + eglErrorName(eglGetError()) + ")";
    return nullptr;
  }
  ++displayUsers()[display];
  auto release = [&] {
    if (--displayUsers()[display] == 0) {
      displayUsers().erase(display);
      eglTerminate(display);
    }
  };
  if (!eglBindAPI(EGL_OPENGL_API)) {
    why += "\n  " + label + ": no desktop OpenGL (eglBindAPI failed)";
    release();
    return nullptr;
  }
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint config_count = 0;
  if (!eglChooseConfig(display, config_attribs, &config, 1, &config_count) || config_count == 0) {
    const EGLint any_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    if (!eglChooseConfig(display, any_attribs, &config, 1, &config_count) || config_count == 0) {
      if (!hasExtension(extensions, "EGL_KHR_no_config_context")) {
        why += "\n  " + label + ": no OpenGL config";
        release();
        return nullptr;
      }
      config = EGL_NO_CONFIG_KHR;
    }
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    4,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    5,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (context == EGL_NO_CONTEXT) {
    why += "\n  " + label + ": no OpenGL 4.5 core context (" + eglErrorName(eglGetError()) + ")";
    release();
    return nullptr;
  }
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    why += "\n  " + label + ": cannot make the context current without a surface (" +
           eglErrorName(eglGetError()) + ")";
    eglDestroyContext(display, context);
    release();
    return nullptr;
  }
  if (!epoxy_is_desktop_gl() || epoxy_gl_version() < 45) {
    why += "\n  " + label + ": OpenGL " + std::to_string(epoxy_gl_version()) + " only";
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display, context);
    release();
    return nullptr;
  }
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const std::string description =
      label + ": " + (renderer ? renderer : "?") + ", " + (version ? version : "?");
  lock.unlock();
  return std::make_unique<EglContext>(display, context, description);
}

struct Device {
  EGLDeviceEXT device;
  bool software;
};

std::vector<Device> devices() {
  std::vector<Device> out;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(client, "EGL_EXT_device_enumeration") &&
      !hasExtension(client, "EGL_EXT_device_base"))
    return out;
  EGLint count = 0;
  if (!eglQueryDevicesEXT(0, nullptr, &count) || count <= 0) return out;
  std::vector<EGLDeviceEXT> list(static_cast<size_t>(count));
  if (!eglQueryDevicesEXT(count, list.data(), &count)) return out;
  for (EGLint i = 0; i < count; ++i) {
    const char* ext = eglQueryDeviceStringEXT(list[size_t(i)], EGL_EXTENSIONS);
    out.push_back({list[size_t(i)], hasExtension(ext, "EGL_MESA_device_software")});
  }
  return out;
}

}  // namespace

std::unique_ptr<GlContext> createHeadlessContext() {
  // libepoxy loads libEGL on first use and aborts the process when it is missing; aer does not
  // link libEGL itself (so that commands without GL run on machines without it), hence this check.
  // AER_EGL_LIBRARY names another library to probe, for tests of this message only
  // (tests/bad_input_test.sh sets it to a missing path); libepoxy itself still loads libEGL.so.1.
  const char* const egl_override = std::getenv("AER_EGL_LIBRARY");
  const std::string egl_name =
      egl_override != nullptr && *egl_override ? egl_override : "libEGL.so.1";
  static void* const egl_library = dlopen(egl_name.c_str(), RTLD_LAZY | RTLD_GLOBAL);
  if (egl_library == nullptr) {
    throw Error("no OpenGL 4.5 context through EGL: " + egl_name + " not found; " + kInstallHint);
  }
  // Null without EGL 1.5 / EGL_EXT_client_extensions; then only the default display is tried.
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  const bool platform_base = hasExtension(client, "EGL_EXT_platform_base");
  const bool device_platform = platform_base && hasExtension(client, "EGL_EXT_platform_device");
  const bool surfaceless = platform_base && hasExtension(client, "EGL_MESA_platform_surfaceless");
  const char* forced_env = std::getenv("AER_EGL_PLATFORM");
  const std::string forced = forced_env ? forced_env : "";
  if (!forced.empty() && forced != "device" && forced != "surfaceless" && forced != "default") {
    throw Error("AER_EGL_PLATFORM must be device, surfaceless or default (got \"" + forced + "\")");
  }
  auto allowed = [&](const char* name) { return forced.empty() || forced == name; };

  std::string why;
  const std::vector<Device> list = device_platform ? devices() : std::vector<Device>{};
  // 1. Hardware devices (GPUs), 2. Mesa surfaceless, 3. software devices, 4. the default display.
  if (allowed("device")) {
    for (size_t i = 0; i < list.size(); ++i) {
      if (list[i].software) continue;
      EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, list[i].device, nullptr);
      if (auto c = tryDisplay(d, "EGL device " + std::to_string(i), why)) return c;
    }
  }
  if (allowed("surfaceless")) {
    if (surfaceless) {
      EGLDisplay d =
          eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (auto c = tryDisplay(d, "EGL surfaceless (Mesa)", why)) return c;
    } else {
      why += "\n  EGL surfaceless (Mesa): EGL_MESA_platform_surfaceless not offered";
    }
  }
  if (allowed("device")) {
    for (size_t i = 0; i < list.size(); ++i) {
      if (!list[i].software) continue;
      EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, list[i].device, nullptr);
      if (auto c = tryDisplay(d, "EGL software device " + std::to_string(i), why)) return c;
    }
    if (!device_platform)
      why += "\n  EGL device platform: EGL_EXT_platform_device not offered";
    else if (list.empty())
      why += "\n  EGL device platform: no devices";
  }
  if (allowed("default")) {
    if (auto c = tryDisplay(eglGetDisplay(EGL_DEFAULT_DISPLAY), "EGL default display", why))
      return c;
  }
  throw Error(std::string("no OpenGL 4.5 context through EGL: ") + kInstallHint + why);
}

}  // namespace aer
