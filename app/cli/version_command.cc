#include <sstream>

#include <vtkVersionMacros.h>  // the version the views were built with; no VTK library is loaded for it

#include "cli/commands.h"
#include "limbus/version.h"

namespace limbus::app {

std::string VersionReport() {
  std::ostringstream out;
  out << "limbus " << limbus::Version() << "\n";
  out << "  built for " << limbus::InstructionSet() << "\n";
  out << "  VTK " << VTK_VERSION << "\n";
  for (const auto& [name, version] : limbus::CoreDependencyVersions()) out << "  " << name << " " << version << "\n";
  return out.str();
}

}  // namespace limbus::app
