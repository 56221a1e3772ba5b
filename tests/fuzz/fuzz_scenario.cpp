// Fuzz target: the scenario YAML reader (scenario::parse). Every input is either a scenario or
// a std::invalid_argument naming the source; an accepted scenario keeps the reader's promises
// and survives to_yaml + parse unchanged. The origin's folder does not exist, so `base:` with a
// relative path fails cleanly instead of reading the fuzzing machine's files.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.hpp"
#include "poise/scenario/scenario.hpp"

namespace {

// Where the values came from is not part of the scenario's meaning.
poise::scenario::Scenario without_origins(poise::scenario::Scenario s) {
  s.source.clear();
  auto& e = s.imperfections.model_errors;
  for (auto& m : e.mass)
    m.origin.clear();
  for (auto& c : e.com_shift)
    c.origin.clear();
  e.friction_origin.clear();
  e.torque_limits_origin.clear();
  const auto forget_lines = [](poise::scenario::TaskEntry& entry) {
    entry.line = 0;
    entry.lines.clear();
  };
  for (auto& entry : s.controller.tasks)
    forget_lines(entry);
  if (s.controller.hierarchy) {
    for (auto& level : *s.controller.hierarchy) {
      for (auto& entry : level)
        forget_lines(entry);
    }
  }
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string source = "/nonexistent-poise-fuzz/fuzz.yaml";
  poise::fuzz::expect_read_or_reject(source, [&] {
    const poise::scenario::Scenario s = poise::scenario::parse(text, source);
    // What the reader promises about a scenario it returns (docs/scenarios.md).
    if (!(s.duration > 0.0))
      poise::fuzz::finding("accepted a non-positive duration");
    if (s.hand_target) {
      if (s.hand_target->waypoints.empty())
        poise::fuzz::finding("accepted a hand target without waypoints");
      for (std::size_t i = 1; i < s.hand_target->waypoints.size(); ++i) {
        if (!(s.hand_target->waypoints[i].t > s.hand_target->waypoints[i - 1].t))
          poise::fuzz::finding("accepted waypoint times that do not increase");
      }
    }
    for (std::size_t i = 1; i < s.pushes.size(); ++i) {
      if (s.pushes[i].t < s.pushes[i - 1].t)
        poise::fuzz::finding("pushes not sorted by time");
    }
    for (const auto& m : s.imperfections.model_errors.mass) {
      if (m.random ? !(m.random_min > 0.0 && m.random_min <= m.random_max) : !(m.scale > 0.0))
        poise::fuzz::finding("accepted a non-positive or inverted mass scale");
    }
    if (s.imperfections.delay < 0 || s.imperfections.delay > 1000)
      poise::fuzz::finding("accepted a delay outside 0..1000");
    const std::string yaml = poise::scenario::to_yaml(s);
    poise::scenario::Scenario back;
    try {
      back = poise::scenario::parse(yaml, source);
    } catch (const std::invalid_argument& e) {
      poise::fuzz::finding(std::string("to_yaml's output does not parse: ") + e.what() + "\n" +
                           yaml);
    }
    if (!(without_origins(back) == without_origins(s)))
      poise::fuzz::finding("to_yaml + parse changed the scenario:\n" + yaml);
  });
  return 0;
}
