// Predictive landing correction (issue 13; the open problem of the paper's Fig. 17, Sec. VI-VII).
//
// Landing modification B (Eq. 10-11) finds an unreachable landing only in the final approach of
// its swing, a few cycles before touch-down; the COG generator then hears of the new landing too
// late and swings the ZMP out to redirect the COG. The look-ahead runs the generator's own cycle
// (generator_cycle.hpp: the same COG generator, swing generator, QP and landing modification) on
// a preallocated shadow copy of the generator's state, from the current cycle to the touch-down
// of the swinging step (or the next to swing) and of the one after it, and returns the landings
// that landing modification ended with there. The generator adopts them (modified_by: reach) so
// that the COG plan knows them a whole swing ahead.
//
// Fixed point. Adopting a landing changes the COG plan and so what is reachable: run k starts
// from the generator's state with the landings adopted after run k-1 (run 1: the requested
// landings, after landing modification A) and ends with F(L_k); its residual is
// max_j |F(L_k)_j - L_k_j| over the target steps (lateral_only: of the part of the move along
// the lateral axis of the sole step j lands beside, the part that is adopted). The landings are adopted after every run whose
// residual is at least `tolerance`; the iteration stops when the residual is below it, after
// max_runs runs, or when a residual does not shrink (non_contracting: the last estimate is kept
// and the flag is reported in the cycle output).
//
// When to adopt. Landing modification B alone (the paper) already works on most crossed walks;
// prediction is for the walks where it comes too late. A job's first run is the walk as late
// correction alone would go from the current state; unless `adopt_always`, its estimates are
// adopted only if the shadow's cart-table ZMP (the COG generator's, CogState::zmp_ref) leaves
// the shadow's support polygon by more than `zmp_trigger` somewhere in the run (the ZMP swing of
// Fig. 17 that a late landing move causes). Otherwise the job ends with nothing adopted
// (LookaheadInfo::balanced) and the walk is the paper's. Once triggered, the job iterates.
//
// Real time. A job is requested whenever a landing is set or changed (a footstep added, a change
// applied, the start of a swing); it runs at most `cycles_per_step` shadow cycles per control
// cycle (the rest in the following cycles), each about one generator cycle of work. A request
// during a job restarts it from the new state. record() of nothing, no allocation after the
// constructor.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "legmotion/common.hpp"
#include "legmotion/generator_cycle.hpp"

namespace legmotion {

/// What the look-ahead did in one control cycle (CycleOutput::lookahead).
struct LookaheadInfo {
  bool running = false;      ///< a job is under way at the end of this cycle
  int shadow_cycles = 0;     ///< shadow cycles run in this cycle
  int runs_completed = 0;    ///< shadow runs completed in this cycle
  int run = 0;               ///< the run (1..max_runs) of the job in progress or last completed
  bool adopted = false;      ///< landings were adopted in this cycle
  int adopted_steps = 0;     ///< how many
  double correction = 0.0;   ///< [m] largest move of a landing adopted in this cycle
  double residual = 0.0;     ///< [m] of the last run completed (in this cycle or before)
  bool finished = false;     ///< a job ended in this cycle
  bool converged = false;    ///< ... with its last residual below the tolerance
  bool non_contracting = false;  ///< ... because a residual did not shrink (the last estimate is kept)
  long latency = 0;          ///< cycles from the request to the end of the run adopted in this cycle
  /// [m] the largest distance of the shadow's cart-table ZMP outside its support polygon over the
  /// last run completed (negative: it stayed that far inside)
  double zmp_outside = 0.0;
  /// ... a job ended because its first run kept that ZMP inside (the trigger): late correction
  /// alone keeps the balance, nothing was adopted
  bool balanced = false;
};

class LandingLookahead {
 public:
  /// One run's result for a target step: the landing landing modification ended with at the
  /// shadow's touch-down (valid) and the landing the run started from.
  struct Estimate {
    int step = -1;
    bool valid = false;
    Pose2 landing;  ///< the estimate to adopt: start + the (lateral part of the) move
    Pose2 ended;    ///< where landing modification ended in the shadow
    Pose2 start;    ///< the landing the run started from
  };
  enum class Status { Idle, Running, RunCompleted };

  /// Allocates the shadow (a copy of `main`, its own plan with room for max_footsteps, its own
  /// COG generator and QP). `ctx` must outlive this object.
  LandingLookahead(const CycleContext& ctx, const CycleState& main, const LegQpSettings& qp_settings,
                   std::size_t max_footsteps, int max_runs, double tolerance, int steps = 2,
                   bool lateral_only = true, bool adopt_always = false, double zmp_trigger = 0.0);
  ~LandingLookahead();

  /// A landing was set or changed at cycle `cycle`: a new job starts at the next work() (a job
  /// under way is dropped). from_requests: its first run starts from the requested landings
  /// (a footstep added or changed); otherwise from the commanded ones (a swing started: the
  /// iteration goes on from what earlier jobs adopted).
  void request(long cycle, bool from_requests);
  bool pending() const { return pending_; }
  bool running() const { return running_; }

  /// Runs at most `budget` shadow cycles (`used` tells how many). RunCompleted: estimates() hold
  /// the run's result; call next() after adopting them.
  Status work(const CycleState& main, const std::vector<RealizedFootstep>& footprints, int budget, int& used);
  /// After a completed run (and the adoption): starts run k+1 from `main` if the residual was
  /// at least the tolerance, it shrank, and runs remain; otherwise ends the job.
  void next(const CycleState& main);

  int n_estimates() const { return n_targets_; }
  const Estimate& estimate(int k) const { return estimates_[k]; }
  double residual() const { return residual_; }
  double tolerance() const { return tolerance_; }
  int run() const { return run_; }
  long requested_at() const { return requested_at_; }
  /// Set by next() when the job ended.
  bool converged() const { return converged_; }
  bool non_contracting() const { return non_contracting_; }
  /// Set when a job's first run kept the shadow's ZMP inside (nothing adopted, job ended).
  bool balanced() const { return balanced_; }
  /// [m] the last completed run's largest cart-table ZMP distance outside the support polygon.
  double zmp_outside() const { return zmp_outside_; }
  bool job_finished() const { return job_finished_; }
  void clear_job_finished() { job_finished_ = false; }

 private:
  void start_run(const CycleState& main, const std::vector<RealizedFootstep>* footprints);

  const CycleContext& ctx_;
  std::unique_ptr<CycleState> shadow_;
  std::unique_ptr<LegQp> qp_;
  CycleTrace trace_;
  int max_runs_;
  double tolerance_;
  int steps_;
  bool lateral_only_;
  bool adopt_always_;
  double zmp_trigger_;
  bool from_requests_ = false;
  bool triggered_ = false;     // a run of this job left the support polygon
  bool balanced_ = false;
  double run_outside_ = 0.0;   // of the run under way
  double zmp_outside_ = 0.0;   // of the last completed run

  bool pending_ = false;
  bool running_ = false;
  long requested_at_ = 0;
  int run_ = 0;
  int n_targets_ = 0;
  Estimate estimates_[2];
  long cycles_left_ = 0;
  double residual_ = 0.0;
  double previous_residual_ = 0.0;
  bool converged_ = false;
  bool non_contracting_ = false;
  bool job_finished_ = false;
};

}  // namespace legmotion
