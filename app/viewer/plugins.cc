#include "viewer/plugins.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <set>
#include <sstream>
#include <system_error>

#include <dlfcn.h>
#include <unistd.h>

namespace limbus::app {
namespace {

std::filesystem::path ExecutableDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path(".") : exe.parent_path();
}

std::string DlError() {
  const char* e = dlerror();
  return e ? e : "unknown loader error";
}

}  // namespace

std::filesystem::path LimbusLibraryFolder() {
  return (ExecutableDir() / ".." / LIMBUS_INSTALL_LIBDIR / "limbus").lexically_normal();
}

std::vector<std::filesystem::path> DefaultPluginSearchPath() {
  std::vector<std::filesystem::path> dirs = {LimbusLibraryFolder() / "plugins"};
  if (const char* env = std::getenv("LIMBUS_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string dir;
    while (std::getline(ss, dir, ':'))
      if (!dir.empty()) dirs.emplace_back(dir);
  }
  return dirs;
}

void LibraryCloser::operator()(void* handle) const {
  if (handle) dlclose(handle);
}

bool PluginRegistry::Accept(const std::string& path, const limbus_plugin_descriptor* d, LibraryHandle handle) {
  auto reject = [&](const std::string& reason, int abi) {
    rejected_.push_back({path, reason, abi});
    return false;
  };
  if (!d) return reject("limbus_plugin_entry returned no descriptor", -1);
  // abi_version is the first member in every ABI: read it before anything else.
  if (d->abi_version != LIMBUS_PLUGIN_ABI_VERSION)
    return reject("ABI version mismatch: expected " + std::to_string(LIMBUS_PLUGIN_ABI_VERSION) + ", found " +
                      std::to_string(d->abi_version),
                  d->abi_version);
  if (!d->name || !*d->name) return reject("the descriptor has no name", d->abi_version);
  if (d->overlay_count > 0 && !d->overlays)
    return reject("the descriptor lists overlays but gives none", d->abi_version);
  if (d->overlay_count > 1000) return reject("the descriptor lists more than 1000 overlays", d->abi_version);
  for (const auto& p : loaded_)
    if (std::string(p.descriptor->name) == d->name)
      return reject(std::string("a plugin named \"") + d->name + "\" is already loaded from " + p.path, d->abi_version);
  std::set<std::string> names;
  for (size_t i = 0; i < d->overlay_count; ++i) {
    const limbus_overlay& o = d->overlays[i];
    if (!o.name || !*o.name || !o.draw)
      return reject("overlay " + std::to_string(i) + " has no name or no draw function", d->abi_version);
    if (o.kind != LIMBUS_OVERLAY && o.kind != LIMBUS_ANALYSIS)
      return reject(std::string("overlay \"") + o.name + "\" has an unknown kind " + std::to_string(o.kind),
                    d->abi_version);
    if (!names.insert(o.name).second || FindOverlay(o.name))
      return reject(std::string("overlay name \"") + o.name + "\" is already taken", d->abi_version);
  }
  loaded_.push_back({path, d, std::move(handle)});
  return true;
}

void PluginRegistry::TryLoad(const std::filesystem::path& path) {
  dlerror();
  LibraryHandle handle(dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL));
  if (!handle) {
    rejected_.push_back({path.string(), "cannot load: " + DlError(), -1});
    return;
  }
  dlerror();
  void* symbol = dlsym(handle.get(), LIMBUS_PLUGIN_ENTRY_SYMBOL);
  if (!symbol) {
    rejected_.push_back(
        {path.string(), std::string("missing symbol ") + LIMBUS_PLUGIN_ENTRY_SYMBOL + ": " + DlError(), -1});
    return;
  }
  limbus_plugin_entry_fn entry = nullptr;
  static_assert(sizeof(entry) == sizeof(symbol));
  std::memcpy(&entry, &symbol, sizeof entry);
  Accept(path.string(), entry(), std::move(handle));
}

PluginRegistry PluginRegistry::Load(const std::vector<std::filesystem::path>& dirs) {
  PluginRegistry r;
  r.Accept("(built in)", BuiltinPluginDescriptor(), LibraryHandle());
  std::set<std::filesystem::path> seen;
  for (const auto& dir : dirs) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) continue;
    const std::filesystem::path normal = dir.lexically_normal();
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(normal, ec))
      if (entry.path().extension() == ".so") files.push_back(entry.path());
    std::sort(files.begin(), files.end());  // a fixed order: the first of two same-named plugins wins
    for (const auto& f : files) {
      const auto canonical = std::filesystem::weakly_canonical(f, ec);
      if (!seen.insert(ec ? f : canonical).second) continue;
      r.TryLoad(f);
    }
  }
  return r;
}

PluginRegistry PluginRegistry::LoadDefault() { return Load(DefaultPluginSearchPath()); }

const limbus_overlay* PluginRegistry::FindOverlay(const std::string& name) const {
  for (const auto& p : loaded_)
    for (size_t i = 0; i < p.descriptor->overlay_count; ++i)
      if (name == p.descriptor->overlays[i].name) return &p.descriptor->overlays[i];
  return nullptr;
}

std::vector<std::string> PluginRegistry::DefaultOverlays() const {
  std::vector<std::string> out;
  const limbus_plugin_descriptor* b = BuiltinPluginDescriptor();
  for (size_t i = 0; i < b->overlay_count; ++i) out.emplace_back(b->overlays[i].name);
  return out;
}

}  // namespace limbus::app
