// limbus: command-line entry point.
#include <iostream>
#include <vector>

#include "cli/commands.h"
#include "limbus/io/metadata.h"

int main(int argc, char** argv) {
  CLI::App app{"limbus: geo-referencing of satellite images from the Earth's limb, and QA views of the result",
               "limbus"};
  app.require_subcommand(0, 1);
  bool show_version = false;
  app.add_flag("--version", show_version, "Print limbus's version and the versions of its libraries");

  const std::vector<limbus::app::Command> commands = {
      limbus::app::RegisterGeo(app),      limbus::app::RegisterSimulateDisk(app), limbus::app::RegisterSimulateDay(app),
      limbus::app::RegisterDisk(app),     limbus::app::RegisterView(app),         limbus::app::RegisterTargets(app),
      limbus::app::RegisterPlugins(app),  limbus::app::RegisterMeta(app),         limbus::app::RegisterBatch(app),
      limbus::app::RegisterLandmarks(app)};

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and version print and exit 0; every other parse or validation error is bad input: 2.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (show_version) {
    std::cout << limbus::app::VersionReport();
    return 0;
  }
  try {
    for (const auto& command : commands) {
      if (command.subcommand->parsed()) return command.run();
    }
    std::cout << app.help();
    return 0;
  } catch (const limbus::app::UsageError& e) {
    std::cerr << "limbus: error: " << e.what() << "\n";
    return 2;
  } catch (const limbus::InputError& e) {
    std::cerr << "limbus: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "limbus: error: " << e.what() << "\n";
    return 1;
  }
}
