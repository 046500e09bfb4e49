/* Test plugin: a shared library without limbus_plugin_entry. */
__attribute__((visibility("default"))) int limbus_plugin_entry_misspelt(void) { return 1; }
