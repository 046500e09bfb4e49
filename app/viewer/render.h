// The views' VTK parts the viewer's files share (and its tests check): the
// residual chart and the window's screenshot or interaction. Only the viewer
// library and the render module include this; the program does not.
#pragma once

#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include "viewer/disk_scene.h"
#include "viewer/headless.h"
#include "viewer/target_scene.h"
#include "viewer/viewer.h"

namespace limbus::app {

// The residual-against-position-angle chart (VTK charts), in its own renderer.
vtkSmartPointer<vtkRenderer> ResidualChartRenderer(const DiskSceneInput& input, const ViewOptions& options);

// A screenshot when options.screenshot is set, else an interactive window until it is closed.
int RenderOrInteract(vtkRenderWindow* window, const ViewOptions& options, const DisplayGuard& display);

}  // namespace limbus::app
