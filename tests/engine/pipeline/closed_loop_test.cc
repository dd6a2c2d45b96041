// The closed loop: the same seed flies the same flight, plan for plan; another seed another one;
// the flown plans join up (each starts where the vehicle was, at the speed it was flying); and a
// flight that cannot be flown is refused with the reason.
#include "engine/pipeline/closed_loop.h"

#include <string>

#include <gtest/gtest.h>

namespace perch {
namespace {

sim::Scenario ShortRooftop(double seconds) {
  sim::Scenario scenario;
  const Status s = sim::LoadScenario(std::string(PERCH_SCENARIO_DIR) + "/rooftop.json", &scenario);
  EXPECT_TRUE(s.ok()) << s.message();
  if (scenario.closed_loop) scenario.closed_loop->time_limit_s = seconds;
  return scenario;
}

FlightOutcome Fly(const sim::Scenario& scenario, int seed) {
  PipelineOptions options = OptionsForScenario(scenario);
  options.run.threads = 1;
  options.planning.max_time_ms = 0;  // the evaluation budget ends each plan, not the clock
  FlyOptions fly;
  fly.seed = seed;
  FlightOutcome outcome;
  const Status s = FlyClosedLoop(scenario, options, fly, nullptr, CancelToken(), &outcome);
  EXPECT_TRUE(s.ok()) << s.message();
  return outcome;
}

TEST(ClosedLoopTest, IsDeterministicForASeed) {
  const sim::Scenario scenario = ShortRooftop(6.0);
  const FlightOutcome a = Fly(scenario, 4), b = Fly(scenario, 4), c = Fly(scenario, 5);
  ASSERT_GT(a.iterations.size(), 3u);
  ASSERT_EQ(a.iterations.size(), b.iterations.size());
  for (std::size_t i = 0; i < a.iterations.size(); ++i) {
    const Plan& p = a.iterations[i].plan;
    const Plan& q = b.iterations[i].plan;
    EXPECT_EQ(a.iterations[i].t_s, b.iterations[i].t_s);
    EXPECT_EQ(p.terms.cost, q.terms.cost) << "iteration " << i;
    for (int axis = 0; axis < kFlatAxes; ++axis) EXPECT_EQ(p.trajectory.coefficients(axis), q.trajectory.coefficients(axis));
  }
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.path_length_m, b.path_length_m);
  EXPECT_EQ(a.perception.report.field.observations, b.perception.report.field.observations);
  // Another seed: another tracking error and other perception noise.
  EXPECT_NE(a.path_length_m, c.path_length_m);
}

TEST(ClosedLoopTest, TheFlownPlansJoinUp) {
  const sim::Scenario scenario = ShortRooftop(6.0);
  const FlightOutcome o = Fly(scenario, 2);
  ASSERT_GT(o.flown.size(), 2u);
  // The first starts at the scenario's initial state.
  const sim::ClosedLoopSetup& setup = *scenario.closed_loop;
  EXPECT_LT((o.flown[0].Evaluate(0.0, 0).head<3>() - *setup.start_position_m).norm(), 1e-9);
  EXPECT_LT((o.flown[0].Evaluate(0.0, 1).head<3>() - *setup.start_velocity_mps).norm(), 1e-9);
  for (std::size_t i = 1; i < o.flown.size(); ++i) {
    const double t = o.flown[i].t0();
    EXPECT_DOUBLE_EQ(o.flown_until[i - 1], t);
    // The vehicle strays from its plan by the tracking error only; it flies the plan's velocity.
    EXPECT_LT((o.flown[i].Evaluate(t, 0).head<3>() - o.flown[i - 1].Evaluate(t, 0).head<3>()).norm(),
              6 * setup.tracking_error_m);
    EXPECT_LT((o.flown[i].Evaluate(t, 1) - o.flown[i - 1].Evaluate(t, 1)).norm(), 1e-6);
  }
  EXPECT_EQ(o.end, "time limit");
  EXPECT_FALSE(o.landed);
  EXPECT_GT(o.path_length_m, 0);
}

TEST(ClosedLoopTest, RefusesWhatCannotBeFlown) {
  sim::Scenario scenario = ShortRooftop(2.0);
  PipelineOptions options = OptionsForScenario(scenario);
  FlightOutcome outcome;
  FlyOptions fly;
  fly.perception = "radar";
  Status s = FlyClosedLoop(scenario, options, fly, nullptr, CancelToken(), &outcome);
  EXPECT_NE(s.message().find("perception 'radar'"), std::string::npos) << s.message();
  fly.perception = "emulated";
  options.mission.interest_point_m.reset();
  s = FlyClosedLoop(scenario, options, fly, nullptr, CancelToken(), &outcome);
  EXPECT_NE(s.message().find("interest_point_m"), std::string::npos) << s.message();
  scenario.closed_loop.reset();
  s = FlyClosedLoop(scenario, OptionsForScenario(scenario), fly, nullptr, CancelToken(), &outcome);
  EXPECT_NE(s.message().find("no closed_loop block"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace perch
