// limbus/simulation/target_simulation_report.h -- the report of a simulated
// paper table (`limbus targets simulate --report`): the set-up, each area's
// three estimators' RMS error tables beside the paper's, and the figures the
// comparison rests on. docs/targets.md describes the fields.
#pragma once

#include <string>

#include "limbus/simulation/target_simulation.h"

namespace limbus {

// The largest relative difference of the collinearity and law-of-sines total
// errors over an area's 16 targets.
double CollinearitySinesGap(const AreaResult& area);

// The median over both areas' 32 targets of the law of sines' total error over
// the paper's Table `table`.
double MedianSinesToPaperRatio(const TargetSimulationResult& result, int table);

// The report as JSON text; `seconds`: the simulation's wall time.
std::string TargetSimulationReportJson(const TargetSimulationResult& result, int table, double seconds);

}  // namespace limbus
