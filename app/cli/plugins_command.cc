// `limbus plugins`: what is loaded, one line each, and what was rejected.
#include <iostream>

#include "cli/commands.h"
#include "viewer/plugins.h"

namespace limbus::app {

Command RegisterPlugins(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "plugins",
      "List the viewer plugins found (built in, next to the install, $LIMBUS_PLUGIN_PATH) and those rejected");
  return {sub, [] {
            const PluginRegistry registry = PluginRegistry::LoadDefault();
            for (const auto& p : registry.loaded()) {
              std::cout << p.descriptor->name << " " << (p.descriptor->version ? p.descriptor->version : "?")
                        << " (ABI " << p.descriptor->abi_version << ") " << p.path << ":";
              for (size_t i = 0; i < p.descriptor->overlay_count; ++i) {
                const limbus_overlay& o = p.descriptor->overlays[i];
                std::cout << (i ? ", " : " ") << o.name << (o.kind == LIMBUS_ANALYSIS ? " [analysis]" : " [overlay]");
              }
              std::cout << "\n";
            }
            for (const auto& r : registry.rejected()) std::cout << "rejected " << r.path << ": " << r.reason << "\n";
            std::cout << "search path:";
            for (const auto& d : DefaultPluginSearchPath()) std::cout << " " << d.lexically_normal().string();
            std::cout << "\n";
            return 0;
          }};
}

}  // namespace limbus::app
