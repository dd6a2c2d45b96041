// perch-gui --bench-replan N: how long the analyst waits from a weight change to the new
// trajectory on screen. After the replay, N edits of alpha2 (alternately up and back, through
// the objective panel's spin box, as a click would make them) each wait for the plan's first
// render (PlanningController::PlanOnScreen). Prints the median and the 90th percentile of that
// latency and, as the baseline measured in the same run, of the worker's part alone (the plan
// and its footprints: what perch plan would spend), then quits (0; 1 when a plan never came).
#pragma once

namespace perch::ui {
class MainWindow;
}

namespace perch::app {

void StartReplanBenchmark(perch::ui::MainWindow* window, int edits);

}  // namespace perch::app
