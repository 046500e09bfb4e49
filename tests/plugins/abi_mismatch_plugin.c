/* Test plugin: a descriptor from a future ABI. The app must read only
 * abi_version and reject it. */
#include "limbus/plugin_api.h"
static const limbus_plugin_descriptor kDescriptor = {LIMBUS_PLUGIN_ABI_VERSION + 1, "future", "9", 0, 0};
__attribute__((visibility("default"))) const limbus_plugin_descriptor* limbus_plugin_entry(void) {
  return &kDescriptor;
}
