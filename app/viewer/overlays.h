// Running overlays and analyses (built in or from plugins) on a disk scene:
// each gets a read-only limbus_disk_view, draws through a sink into its own
// VTK actor (a layer the window can toggle) and may add text lines.
#pragma once

#include <string>
#include <vector>

#include <vtkActor.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include "viewer/disk_scene.h"
#include "viewer/plugins.h"

namespace limbus::app {

struct OverlayResult {
  std::string name;
  int kind = LIMBUS_OVERLAY;
  vtkSmartPointer<vtkPolyData> geometry;  // world coordinates (x = column, y = -line)
  vtkSmartPointer<vtkActor> actor;
  std::vector<std::string> text;
  int polylines = 0, points = 0;
  std::string error;  // the overlay's own message when it failed; nothing drawn then
};

// Throws InputError for a name no loaded plugin provides (listing those that exist).
std::vector<OverlayResult> RunOverlays(const DiskSceneInput& input, const PluginRegistry& registry,
                                       const std::vector<std::string>& names);

// Adds each overlay's actor to the scene's renderer and layers, and its text to the panel.
void AddOverlaysToScene(DiskScene& scene, const std::vector<OverlayResult>& overlays);

}  // namespace limbus::app
