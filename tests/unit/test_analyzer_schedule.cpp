// The analyzers' schedules (run/analyzer.hpp): on several ranks the driver asks every analyzer
// whether it is due (Analyzer::due, TimeTrigger::pending) before anything is gathered, and then
// records (after_step, TimeTrigger::due). The question must give the answer the recording then
// acts on, or a rank would gather for nothing or an analyzer would record without its grains.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "ripples/core/grains.hpp"
#include "ripples/run/analyzer.hpp"

namespace ripples {
namespace {

// An analyzer that counts what it recorded.
class Counting final : public Analyzer {
 public:
  explicit Counting(real interval, std::uint64_t every = 1) : Analyzer(interval), every_(every) {}
  const char* name() const override { return "counting"; }
  void end_of_run(const RunEnd&) override {}
  std::vector<std::uint64_t> steps;

 protected:
  void record(const RunView& run) override {
    if (due_at_step(run.step)) steps.push_back(run.step);
  }
  bool due_at_step(std::uint64_t step) const override { return step % every_ == 0; }
  void save_state(StateOut&) const override {}
  void load_state(const StateIn&) override {}

 private:
  std::uint64_t every_;
};

// Steps of dt from t = 0, asking before each recording: every "due" is followed by a record and
// every record was announced.
void expect_due_matches_records(Counting& a, real dt, std::uint64_t steps) {
  const Grains none;
  for (std::uint64_t s = 0; s <= steps; ++s) {
    const real t = static_cast<real>(s) * dt;
    const bool announced = a.due(s, t);
    const std::size_t before = a.steps.size();
    a.after_step(RunView{none, t, s, nullptr, {}, [] {}});
    EXPECT_EQ(announced, a.steps.size() == before + 1) << "step " << s << ", t = " << t;
  }
}

TEST(AnalyzerSchedule, TimeTriggerPendingIsWhatDueDoes) {
  // Intervals that are and are not whole numbers of steps, late calls that skip times.
  for (const real interval : {real(0.1), real(0.25), real(1) / 3, real(0.0007)}) {
    TimeTrigger a{interval}, b{interval};
    for (int s = 0; s < 5000; ++s) {
      const real t = s * real(0.00075) + (s % 97 == 0 ? real(0.3) : real(0));
      const bool pending = a.pending(t);
      EXPECT_EQ(pending, b.due(t)) << "interval " << interval << ", t = " << t;
      a.due(t);
    }
  }
}

TEST(AnalyzerSchedule, DueAnnouncesEveryRecordOnATimeTrigger) {
  Counting a(0.1);
  expect_due_matches_records(a, 0.00075, 4000);
  EXPECT_EQ(a.steps.size(), 31u);  // t = 0, 0.1, ..., 3.0 (3 sqrt(d/g) in 4000 steps of 0.00075)
}

TEST(AnalyzerSchedule, DueAnnouncesEveryRecordOnAStepSchedule) {
  Counting a(0, 5);  // every 5 steps, as the transport diagnostics
  expect_due_matches_records(a, 0.00075, 1000);
  EXPECT_EQ(a.steps.size(), 201u);  // steps 0, 5, ..., 1000
}

}  // namespace
}  // namespace ripples
