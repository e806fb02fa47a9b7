#include "ripples/run/analyzer.hpp"

#include "ripples/io/checkpoint.hpp"

namespace ripples {

void Analyzer::after_step(const RunView& run) {
  if (trigger_.interval <= 0 || trigger_.due(run.time)) record(run);
}

bool Analyzer::due(std::uint64_t step, real t) const {
  return trigger_.interval <= 0 ? due_at_step(step) : trigger_.pending(t);
}

void Analyzer::save(StateOut& s) const {
  if (trigger_.interval > 0) s.put("trigger_next", trigger_.next);
  save_state(s);
}

void Analyzer::load(const StateIn& s, real legacy_next) {
  if (trigger_.interval > 0) trigger_.next = s.has("trigger_next") ? s.get_real("trigger_next") : legacy_next;
  load_state(s);
}

}  // namespace ripples
