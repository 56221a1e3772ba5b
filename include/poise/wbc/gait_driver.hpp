// The controller's gait component (docs/wbc.md, "Adaptive gait and stepping on demand"): the
// footholds and the record of where the feet landed, the soles held at each tick, the point-mass
// preview that carries the gait plan, stepping on demand (SteppingOnDemand: tasks whose target is
// out of reach ask for steps, Task::walk_request) and, with the adaptive gait, the step timer
// (walk::StepTimer). GaitDriver::update() runs once per tick before the problem is built and
// fills TickInputs (contacts, capture_margin); the controller builds the problem on its preview.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "poise/robot/data.hpp"
#include "poise/walk/gait.hpp"
#include "poise/walk/preview.hpp"
#include "poise/walk/step_timing.hpp"
#include "poise/wbc/task.hpp"

namespace poise::wbc {

// When a reaching task needs the robot to walk (stepping on demand, docs/wbc.md). Every task with
// a walk request in force (Task::walk_request: site_position) asks for steps while its point is
// further than `reached` from the target and either the target is out of reach — its horizontal
// distance from the top of the task's chain (the shoulder, for a hand) exceeds the horizontal
// reach its height leaves, sqrt((reach_fraction L)² − dz²) with L the chain's length, at least
// min_horizontal_reach (± hysteresis) — or the point has stopped getting closer (less than
// stall_speed for stall_time).
struct Stepping {
  double reach_fraction = 0.85;
  double min_horizontal_reach = 0.3;  // m
  double hysteresis = 0.02;           // m
  double reached = 0.02;              // m
  double stall_speed = 0.02;          // m/s
  double stall_time = 0.5;            // s
  // m: while the robot is still stepping (SteppingOnDemand::update's `stepping`), a point that
  // arrived stays arrived until it is this far from its target, and only then walks again: the
  // CoM's sway in the steps that stop a walk carries a hand reached at arm's length up to 5 cm
  // off (turn_around.yaml), and walking on from there circled the target. Standing, twice
  // `reached`.
  double release = 0.1;
  // Throws std::invalid_argument naming `where`.field.
  void validate(const std::string& where) const;
};

// Turning (docs/wbc.md "Turning"): every tick, before the preview is updated, the gait decides
// the heading the footsteps turn towards (walk::Preview::set_heading). A walk request whose
// target lies further than `distance` horizontally from its reach origin (the shoulder, for a
// hand) turns the robot to face it, until it is within distance - hysteresis (the farthest such
// target; it is also TickInputs::walk_target, which walk_velocity may walk towards): the
// heading at which the reach origin looks straight at the target, within `aim_offset` of the
// direction from the CoM. Otherwise a velocity command (walk_velocity) turns the steps at its yaw
// rate. With neither, each step lands parallel to its stance foot. A faced target whose point is
// on it (SteppingOnDemand::arrived) stops the walk (TickInputs::walk_arrived) and its last
// heading is held. A target within `behind` rad of
// straight behind is turned towards the way first chosen as long as it stays there, so that noise
// never flips the direction of the turn.
struct Turning {
  bool enabled = false;
  double distance = 0.5;    // m
  double hysteresis = 0.1;  // m
  double behind = 0.3;      // rad
  // rad: at most this between the heading and the direction from the CoM to the target, the
  // turn that makes the reaching chain's top (a shoulder) look straight at it. At 0.2 a target
  // where the turning ended (0.4 m from the shoulder) stayed in front of the CoM, across the body
  // from the reaching shoulder, where the arm could not go (shoulder roll and elbow at their
  // limits): the robot stepped beside it and the hand stayed 4-10 cm short (docs/wbc.md).
  double aim_offset = 0.5;
  // Throws std::invalid_argument naming `where`.field.
  void validate(const std::string& where) const;
};

// Stepping on demand: whether the walk requests of this tick ask for steps. One slot per request
// (the controller's tasks, in order), each with its own stall and latch state.
class SteppingOnDemand {
 public:
  explicit SteppingOnDemand(const Stepping& config = {}) : config_(config) {}
  const Stepping& config() const { return config_; }
  // Slots for `n` requests (allocates; outside the ticks), all cleared.
  void resize(std::size_t n);
  // A new run: every slot cleared, not walking.
  void reset();
  // At time t (s, any clock that moves forward) with one request per slot (a size that differs
  // from the slots' resizes them, which allocates): true while some request asks for steps.
  // `stepping`: a step is in the air or has just landed with the plan going on (single or
  // transitional double support).
  bool update(double t, std::span<const WalkRequest> requests, bool stepping = false);
  bool walking() const { return walking_; }
  // Whether request i's point is at its target: within `reached` of it, until it is twice as far
  // (`release` while stepping) or the waypoint changes (false for a slot that update() has not
  // seen).
  bool arrived(std::size_t i) const { return i < slots_.size() && slots_[i].arrived; }

 private:
  struct Slot {
    double last_error = -1.0, last_t = -1.0, stalled_since = -1.0;
    bool latched = false;  // stalled once: walks until the target is reached (or changes)
    bool arrived = false;  // within `reached` (hysteresis: until twice as far, or `release`)
    int waypoint = -1;
  };
  Stepping config_;
  std::vector<Slot> slots_;
  bool walking_ = false;
};

struct GaitDriverConfig {
  // gait.adaptive: the step timing is decided every tick by `timing` (walk::StepTimer) and the
  // robot steps on demand (`stepping`); false: the paper's fixed timeline.
  walk::GaitConfig gait;
  walk::StepTimingConfig timing;
  Stepping stepping;
  Turning turning;
  walk::PreviewConfig preview;
  // Take the preview's CoM height from the state at reset() (CoM above the soles) instead of
  // preview.com_height.
  bool com_height_from_state = true;
};

// How many landings the footstep record keeps. The record is bounded so that a tick never
// allocates: once it holds this many, each landing drops the oldest (footsteps_dropped() counts
// them).
inline constexpr std::size_t kFootstepRecordCapacity = 4096;

class GaitDriver {
 public:
  // Throws std::invalid_argument naming the PreviewConfig / GaitConfig / StepTimingConfig field.
  explicit GaitDriver(const GaitDriverConfig& config);
  ~GaitDriver();
  GaitDriver(const GaitDriver&) = delete;
  GaitDriver& operator=(const GaitDriver&) = delete;

  const GaitDriverConfig& config() const { return config_; }

  // Slots for the walk requests of `n` tasks (SteppingOnDemand::resize; allocates).
  void track_requests(std::size_t n) { demand_.resize(n); }

  // Starts a run at the state in `robot`: the footholds from the sole sites (the record's first
  // two entries), the ground height, a new preview whose plan starts again from the gait
  // configuration (CoM height from the state if so configured), stepping on demand cleared.
  // Sets in.preview, in.footholds and in.com_height_ref (the CoM height the com_height task
  // holds: the state's, or ground + preview.com_height).
  void reset(const robot::Data& robot, TickInputs& in);

  // One tick, t_rel seconds after reset(), with in.robot at this tick's state and in.com_offset
  // estimated (the preview runs on the CoM shifted by it). In order:
  //   1. steps whose landing time passed: the sole's actual pose becomes the foothold (and the
  //      next step's reference) and is recorded;
  //   2. the timeline's phase and the soles held (in.contacts, contacts());
  //   3. adaptive gait: the walk demand from `requests` (one per task, Task::walk_request) and
  //      `command` (a task's velocity command in force, Task::velocity_command; nullptr: none);
  //      with turning, the heading of the steps to come (in.heading, in.walk_target);
  //   4. Preview::update with the CoM, the footholds and the swing sole;
  //   5. adaptive gait: the step timer re-decides the plan from the preview (its inputs: c̈₀ with
  //      the CoP now in the support, the support foot's heading, the swing sole and `last_plan`'s
  //      landing, the footsteps the last solve planned); when the plan changed the preview is
  //      updated again. in.capture_margin is the chosen plan's (+inf with the fixed gait).
  // Anything else the preview takes as given for the steps to come belongs between 3 and 4,
  // where the requests and the plan are at hand. No allocation after the first call.
  void update(double t_rel, std::span<const WalkRequest> requests, const VelocityCommand* command,
              std::span<const walk::Footstep> last_plan, TickInputs& in);

  const walk::Preview& preview() const { return *preview_; }
  walk::Preview& preview() { return *preview_; }
  const walk::Footholds& footholds() const { return footholds_; }
  // Where each foot actually landed, in order: the first two are the initial feet, unless more
  // than kFootstepRecordCapacity landings dropped the oldest.
  const std::vector<walk::Footstep>& footstep_record() const { return record_; }
  std::size_t footsteps_dropped() const { return dropped_; }
  // The timeline's phase at this tick (before the step timer re-timed the plan) and the soles
  // held during it.
  const walk::Phase& phase() const { return phase_; }
  const robot::SoleContacts& contacts() const { return contacts_; }
  double ground_height() const { return ground_height_; }  // mean sole height at reset(), m
  // Adaptive gait: whether a request asked for steps, and this tick's step timing decision
  // (default-constructed with the fixed gait).
  bool walk_demand() const { return walk_demand_; }
  const walk::StepTimingDecision& timing() const { return timing_; }
  const walk::StepTimer* timer() const { return timer_.get(); }  // nullptr: fixed gait
  const SteppingOnDemand& stepping() const { return demand_; }
  // The heading the steps turn towards this tick (inactive: each parallel to its stance foot).
  const walk::HeadingTarget& heading_target() const { return heading_target_; }

 private:
  void record_landings(double t_rel, const robot::Data& robot);
  void record(const walk::Footstep& f);
  void decide_heading(double t_rel, std::span<const WalkRequest> requests,
                      const VelocityCommand* command, TickInputs& in);
  void choose_step_timing(double t_rel, const TickInputs& in, bool single,
                          std::span<const walk::Footstep> last_plan);

  GaitDriverConfig config_;
  std::unique_ptr<walk::Preview> preview_;  // owns the gait plan (Preview::timeline())
  std::unique_ptr<walk::StepTimer> timer_;  // adaptive gait only
  SteppingOnDemand demand_;
  walk::Footholds footholds_;
  std::vector<walk::Footstep> record_;
  std::size_t dropped_ = 0;
  int steps_landed_ = 0;
  double ground_height_ = 0.0;
  walk::Phase phase_;
  robot::SoleContacts contacts_;
  walk::SwingState swing_;
  bool walk_demand_ = false;
  walk::StepTimingDecision timing_;
  walk::HeadingTarget heading_target_;
  bool facing_target_ = false;         // turning: a far target is being faced (hysteresis)
  walk::HeadingTarget faced_heading_;  // the last heading a far target was faced with
  int turn_sign_ = 0;        // the way round chosen for a target behind: +1 left, -1 right
  bool recovering_ = false;  // the last tick's step timing found no capturable plan
};

}  // namespace poise::wbc
