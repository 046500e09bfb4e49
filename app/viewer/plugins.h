// Finding, checking and loading viewer plugins (plugins/include/limbus/plugin_api.h).
//
// Search path, in order: the built-in plugin (compiled into the app, through
// the same descriptor), <dir of the limbus executable>/../<libdir>/limbus/plugins
// (next to the install, and the same place in the build tree), then each
// directory of $LIMBUS_PLUGIN_PATH (colon-separated). Every *.so in them is
// tried. A plugin is rejected, with its path, the reason and the loader's
// error, when it cannot be loaded, lacks limbus_plugin_entry, returns no
// descriptor, has another ABI version, or has a malformed descriptor or a
// name already taken. Rejection never stops the app.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "limbus/plugin_api.h"

namespace limbus::app {

// Closes a dlopen handle.
struct LibraryCloser {
  void operator()(void* handle) const;
};
using LibraryHandle = std::unique_ptr<void, LibraryCloser>;

struct LoadedPlugin {
  std::string path;  // "(built in)" for the built-in plugin
  const limbus_plugin_descriptor* descriptor = nullptr;
  LibraryHandle handle;  // null for the built-in plugin; keeps the descriptor's library loaded
};

struct RejectedPlugin {
  std::string path;
  std::string reason;
  int found_abi = -1;  // when a descriptor was found
};

class PluginRegistry {
 public:
  // The built-in plugin and every plugin in `dirs`.
  static PluginRegistry Load(const std::vector<std::filesystem::path>& dirs);
  // Load(DefaultSearchPath()).
  static PluginRegistry LoadDefault();

  const std::vector<LoadedPlugin>& loaded() const { return loaded_; }
  const std::vector<RejectedPlugin>& rejected() const { return rejected_; }
  // The overlay of that name from any loaded plugin, or null.
  const limbus_overlay* FindOverlay(const std::string& name) const;
  // Names of the built-in plugin's overlays: on by default.
  std::vector<std::string> DefaultOverlays() const;

 private:
  void TryLoad(const std::filesystem::path& path);
  // Takes the handle when it accepts the plugin; otherwise the handle closes the library.
  bool Accept(const std::string& path, const limbus_plugin_descriptor* d, LibraryHandle handle);
  std::vector<LoadedPlugin> loaded_;
  std::vector<RejectedPlugin> rejected_;
};

// <bindir>/../<libdir>/limbus of the running program: where the render
// module and the plugins folder are, in the build tree as in an install.
std::filesystem::path LimbusLibraryFolder();
// That folder's plugins/, then each folder of $LIMBUS_PLUGIN_PATH (':'-separated).
std::vector<std::filesystem::path> DefaultPluginSearchPath();

// The built-in plugin's descriptor ("limbus.builtin").
const limbus_plugin_descriptor* BuiltinPluginDescriptor();

}  // namespace limbus::app
