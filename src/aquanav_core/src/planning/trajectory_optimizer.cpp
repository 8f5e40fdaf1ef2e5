// PLACEHOLDER until the optimiser lands (issue 3): aquanav/trajopt report "not implemented yet".
#include "planner_factories.h"

namespace aquanav {
namespace {
class NotImplementedPlanner : public Planner {
 public:
  explicit NotImplementedPlanner(bool c) : correction_(c) {}
  std::string name() const override { return correction_ ? "aquanav" : "trajopt"; }
  PlanResult plan(const PlanRequest&) override {
    PlanResult r;
    r.reason = "not implemented yet";
    return r;
  }

 private:
  bool correction_;
};
}  // namespace

std::unique_ptr<Planner> makeOptimizerPlanner(const PlanningContext&, const PlannerConfig&,
                                              bool with_correction) {
  return std::make_unique<NotImplementedPlanner>(with_correction);
}
}  // namespace aquanav
