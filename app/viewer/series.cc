#include "viewer/series.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include <vtkAxis.h>
#include <vtkBrush.h>
#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkFloatArray.h>
#include <vtkPen.h>
#include <vtkPlotLine.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include "limbus/common/errors.h"
#include "viewer/layout.h"
#include "viewer/render.h"

namespace limbus::app {
namespace {

// One chart: the estimated values with their 1-sigma bars, the others grey,
// the weighted mean as a line.
vtkSmartPointer<vtkChartXY> SeriesChart(const SeriesInput& series, std::size_t k, double t0, int font_px) {
  auto chart = vtkSmartPointer<vtkChartXY>::New();
  chart->SetTitle(SeriesLabel(k));
  chart->GetTitleProperties()->SetFontSize(font_px);
  chart->GetTitleProperties()->SetColor(1, 1, 1);
  chart->GetBackgroundBrush()->SetColor(0, 0, 0, 255);
  for (int axis : {vtkAxis::BOTTOM, vtkAxis::LEFT}) {
    chart->GetAxis(axis)->GetLabelProperties()->SetColor(1, 1, 1);
    chart->GetAxis(axis)->GetLabelProperties()->SetFontSize(std::max(8, font_px - 2));
    chart->GetAxis(axis)->SetTitle("");
  }
  auto add = [&](bool estimated) {
    auto table = vtkSmartPointer<vtkTable>::New();
    auto x = vtkSmartPointer<vtkFloatArray>::New(), y = vtkSmartPointer<vtkFloatArray>::New();
    auto bx = vtkSmartPointer<vtkFloatArray>::New(), by = vtkSmartPointer<vtkFloatArray>::New();
    x->SetName("hours");
    y->SetName("value");
    bx->SetName("bar_hours");
    by->SetName("bar_value");
    for (const SeriesPoint& p : series.points) {
      if ((p.status[k] == "estimated") != estimated) continue;
      const auto h = static_cast<float>((p.unix_s - t0) / 3600.0);
      const double v = SeriesShown(k, p.value[k]), s = SeriesShownSigma(k, p.sigma[k]);
      x->InsertNextValue(h);
      y->InsertNextValue(static_cast<float>(v));
      bx->InsertNextValue(h), by->InsertNextValue(static_cast<float>(v - s));
      bx->InsertNextValue(h), by->InsertNextValue(static_cast<float>(v + s));
    }
    if (x->GetNumberOfTuples() == 0) return;
    const unsigned char c[3] = {static_cast<unsigned char>(estimated ? 255 : 120),
                                static_cast<unsigned char>(estimated ? 220 : 120),
                                static_cast<unsigned char>(estimated ? 60 : 120)};
    if (estimated) {  // 1-sigma bars: segments between pairs of points
      auto bars = vtkSmartPointer<vtkTable>::New();
      bars->AddColumn(bx);
      bars->AddColumn(by);
      auto* line = vtkPlotLine::SafeDownCast(chart->AddPlot(vtkChart::LINE));
      line->SetInputData(bars, 0, 1);
      line->SetPolyLine(false);
      line->SetColor(c[0], c[1], c[2], 255);
    }
    table->AddColumn(x);
    table->AddColumn(y);
    vtkPlot* plot = chart->AddPlot(vtkChart::POINTS);
    plot->SetInputData(table, 0, 1);
    plot->SetColor(c[0], c[1], c[2], 255);
    static_cast<vtkPlotPoints*>(plot)->SetMarkerSize(5.0f);
  };
  add(false);
  add(true);
  const SeriesMean m = WeightedMean(series, k);
  if (m.n > 0 && series.points.size() > 1) {
    auto table = vtkSmartPointer<vtkTable>::New();
    auto x = vtkSmartPointer<vtkFloatArray>::New(), y = vtkSmartPointer<vtkFloatArray>::New();
    x->SetName("hours");
    y->SetName("mean");
    for (const SeriesPoint* p : {&series.points.front(), &series.points.back()}) {
      x->InsertNextValue(static_cast<float>((p->unix_s - t0) / 3600.0));
      y->InsertNextValue(static_cast<float>(SeriesShown(k, m.mean)));
    }
    table->AddColumn(x);
    table->AddColumn(y);
    vtkPlot* line = chart->AddPlot(vtkChart::LINE);
    line->SetInputData(table, 0, 1);
    line->SetColor(80, 200, 255, 255);
  }
  return chart;
}

}  // namespace

int ShowSeries(const SeriesInput& series, const ViewOptions& o) {
  DisplayGuard display(o.screenshot.empty() ? DisplayUse::kWindow : DisplayUse::kOffscreen);
  for (const auto& n : series.notes) std::cerr << "limbus view: " << n << "\n";
  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetMultiSamples(0);
  window->SetSize(o.width_px, o.height_px);
  window->SetWindowName("limbus: corrections over time");
  const ViewLayout layout = LayoutSeriesView(o.width_px, o.height_px, 5);
  // Hours from the start of the first image's UTC day.
  const double t0 = std::floor(series.points.front().unix_s / 86400.0) * 86400.0;
  std::vector<vtkSmartPointer<vtkContextScene>> scenes;
  for (std::size_t k = 0; k < 5; ++k) {
    auto scene = vtkSmartPointer<vtkContextScene>::New();
    scene->AddItem(SeriesChart(series, k, t0, layout.font_px));
    auto actor = vtkSmartPointer<vtkContextActor>::New();
    actor->SetScene(scene);
    auto r = vtkSmartPointer<vtkRenderer>::New();
    const auto vp = layout.Find("chart" + std::to_string(k))->VtkViewport(o.width_px, o.height_px);
    r->SetViewport(vp[0], vp[1], vp[2], vp[3]);
    r->SetBackground(0, 0, 0);
    r->AddActor(actor);
    scene->SetRenderer(r);
    window->AddRenderer(r);
    scenes.push_back(scene);
  }
  const PixelRect& text_rect = *layout.Find("text");
  std::vector<std::string> wrapped;
  const int font = FitTextToRect(SeriesTextLines(series), text_rect, layout.font_px, &wrapped);
  std::string text;
  for (const auto& line : wrapped) text += line + "\n";
  auto actor = vtkSmartPointer<vtkTextActor>::New();
  actor->SetInput(text.c_str());
  actor->GetTextProperty()->SetFontFamilyToCourier();
  actor->GetTextProperty()->SetFontSize(font);
  actor->GetTextProperty()->SetColor(1, 1, 1);
  actor->GetTextProperty()->SetVerticalJustificationToTop();
  actor->SetPosition(6, text_rect.height() - 4);
  auto tr = vtkSmartPointer<vtkRenderer>::New();
  const auto vp = text_rect.VtkViewport(o.width_px, o.height_px);
  tr->SetViewport(vp[0], vp[1], vp[2], vp[3]);
  tr->SetBackground(0.02, 0.02, 0.04);
  tr->AddActor2D(actor);
  window->AddRenderer(tr);
  for (const auto& line : SeriesTextLines(series)) std::cout << line << "\n";
  if (!o.layout_to.empty()) WriteLayout(o.layout_to, LayoutJson(layout, o.width_px, o.height_px));
  return RenderOrInteract(window, o, display);
}

}  // namespace limbus::app
