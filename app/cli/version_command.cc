#include <sstream>

#include <vtkVersion.h>

#include "cli/commands.h"
#include "limbus/version.h"

namespace limbus::app {

std::string VersionReport() {
  std::ostringstream out;
  out << "limbus " << limbus::Version() << "\n";
  out << "  VTK " << vtkVersion::GetVTKVersion() << "\n";
  for (const auto& [name, version] : limbus::CoreDependencyVersions()) out << "  " << name << " " << version << "\n";
  return out.str();
}

}  // namespace limbus::app
