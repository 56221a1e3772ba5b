// Exactness of the solver where it used to fail (docs/hls.md, "Exactness"): rows that are
// independent only by a tiny relative tail, the controller's recorded ticks where cold starts
// stopped early and called it optimal, the controller-realistic random family, the certificate,
// and a unique x under damping.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "level_comparison.hpp"
#include "poise/hls/io.hpp"
#include "poise/hls/solver.hpp"
#include "random_problems.hpp"
#include "reference_cascade.hpp"

namespace poise::hls {
namespace {

using testing::comparable_levels;
using testing::compare_with_reference;
using testing::first_difference;
using testing::lexicographic_compare;
using testing::ProblemGenerator;
using testing::reference_cascade;

// The defect in its smallest form. Level 1 holds x0 = 1; level 2 holds
// 600 (x0 + 4e-11 x1) = 600, i.e. x1 = 0 exactly (a row independent of level 1 only by a tail
// of relative size 4e-11); level 3 wants x1 = 1000. The exact optimum keeps x1 = 0. Dropping the
// stored row's tail (as the solver once did below 1e-10 ||a||) lets level 3 move x1 and leaves
// level 2 violated by 600 * 4e-11 * 1000 = 2.4e-5 while it reports optimal. The row may drift
// within the implied rows' budget (1e-13 of |600| + ||a|| ||x||, docs/hls.md): x1 <= 0.005.
TEST(SolverExactness, ARowIndependentByATinyTailStaysHeld) {
  Problem problem;
  problem.num_variables = 2;
  problem.levels.resize(3);
  problem.levels[0].resize(1, 2);
  problem.levels[0].A << 1.0, 0.0;
  problem.levels[0].lower << 1.0;
  problem.levels[0].upper << 1.0;
  problem.levels[1].resize(1, 2);
  problem.levels[1].A << 600.0, 600.0 * 4e-11;
  problem.levels[1].lower << 600.0;
  problem.levels[1].upper << 600.0;
  problem.levels[2].resize(1, 2);
  problem.levels[2].A << 0.0, 1.0;
  problem.levels[2].lower << 1000.0;
  problem.levels[2].upper << 1000.0;
  Solver solver;
  ASSERT_EQ(solver.solve(problem), Status::kOptimal);
  const Eigen::VectorXd v = io::level_violations(problem, solver.solution().x);
  EXPECT_LE(v[0], 1e-12);
  EXPECT_LE(v[1], 1.3e-10) << "x = " << solver.solution().x.transpose();
  EXPECT_GE(v[2], 1000.0 - 0.0051) << "x = " << solver.solution().x.transpose();
}

// Ticks of Test 2 with pushes (physics) where a cold start once reported optimal at level
// violations 3.2e-5 (517, level 2), 4.8e-5 (519, level 2) and 1.8e-9 (1797, level 1); the
// optimum (warm start, reference cascade and LexLS agree) is below 1e-12 on those levels.
class RecordedTick : public ::testing::TestWithParam<std::string> {};

TEST_P(RecordedTick, ColdAndWarmReachTheOptimum) {
  const io::ProblemFile file =
      io::read_problem_file(std::string(POISE_HLS_FIXTURES_DIR) + "/" + GetParam());
  ASSERT_TRUE(file.solution.has_value());
  const Problem& problem = file.problem;
  const Eigen::VectorXd stored = io::level_violations(problem, *file.solution);
  Solver cold;
  ASSERT_EQ(cold.solve(problem), Status::kOptimal);
  const Eigen::VectorXd vc = io::level_violations(problem, cold.solution().x);
  Solver warm;
  const WarmStart guess{&*file.solution, nullptr};
  ASSERT_EQ(warm.solve(problem, guess), Status::kOptimal);
  const Eigen::VectorXd vw = io::level_violations(problem, warm.solution().x);
  for (const Eigen::VectorXd* v : {&vc, &vw}) {
    const int k = first_difference(*v, stored);
    EXPECT_EQ(k, -1) << (v == &vc ? "cold" : "warm") << " level " << k << ": " << (*v)[k]
                     << " vs the controller's " << stored[k];
  }
  for (int k = 0; k + 1 < problem.num_levels(); ++k)  // the held levels are met to rounding
    EXPECT_LE(vc[k], 1e-9) << "level " << k;
  EXPECT_LE(cold.solution().certificate.worst(), Options{}.certificate_tolerance);
  // The last level is damped (mu = 1e-8): one x, whatever the start.
  EXPECT_LE((cold.solution().x - warm.solution().x).norm(),
            1e-6 * (1.0 + cold.solution().x.norm()));
}

INSTANTIATE_TEST_SUITE_P(Fixtures, RecordedTick,
                         ::testing::Values("reach_push_physics_tick_000517.json",
                                           "reach_push_physics_tick_000519.json",
                                           "reach_push_physics_tick_001797.json"));

// A fixture from a random search against the reference (problem, the reference cascade's
// solution, for warm starts the guess)
// solved warm from its guess or cold: the level violations of the solver and of the reference.
struct GuessedSolve {
  bool loaded = false;
  io::ProblemFile file;
  Status status = Status::kOptimal;
  Eigen::VectorXd reference, mine;
  double certificate = 0.0;
};

GuessedSolve solve_fixture(const std::string& name, bool from_guess) {
  GuessedSolve run;
  run.file = io::read_problem_file(std::string(POISE_HLS_FIXTURES_DIR) + "/" + name);
  if (!run.file.solution.has_value() || (from_guess && !run.file.solution_guess.has_value()))
    return run;
  run.loaded = true;
  run.reference = io::level_violations(run.file.problem, *run.file.solution);
  Solver solver;
  run.status = from_guess
                   ? solver.solve(run.file.problem, WarmStart{&*run.file.solution_guess, nullptr})
                   : solver.solve(run.file.problem);
  run.mine = io::level_violations(run.file.problem, solver.solution().x);
  run.certificate = solver.solution().certificate.worst();
  return run;
}

GuessedSolve solve_from_the_files_guess(const std::string& name) {
  return solve_fixture(name, true);
}

// The fixture was read, its solve says optimal and is not lexicographically worse than the
// reference (better is allowed: the reference trades rounding-level violations of a level
// above). Call under ASSERT_NO_FATAL_FAILURE.
void expect_optimal_and_not_worse(const GuessedSolve& run, const char* start) {
  ASSERT_TRUE(run.loaded);
  ASSERT_EQ(run.status, Status::kOptimal) << start;
  EXPECT_LE(lexicographic_compare(run.mine, run.reference), 0)
      << start << ": solver " << run.mine.transpose() << ", reference "
      << run.reference.transpose();
}

// Cold and from the file's guess: optimal, not worse than the reference, and certified.
void expect_certified_from_both_starts(const std::string& fixture) {
  for (const bool from_guess : {false, true}) {
    const GuessedSolve run = solve_fixture(fixture, from_guess);
    ASSERT_NO_FATAL_FAILURE(expect_optimal_and_not_worse(run, from_guess ? "warm" : "cold"));
    EXPECT_LE(run.certificate, Options{}.certificate_tolerance);
  }
}

// A warm start from a random guess (a controller-realistic problem; the file's solution is the
// reference cascade's) once took a level-0 bound into the hard block as a pivot of 1e-12 (the
// hard rows nearly implied it) and then a frozen row as one of 4e-11: multipliers of 1e13, whose
// rounding excused a stationarity residual as large as the gradient, and the solver reported
// optimal 0.3 % above the last level's optimum. It must reach the optimum and say so.
TEST(SolverExactness, NearlyDependentHardRowsDoNotCertifyAWrongPoint) {
  const GuessedSolve run = solve_from_the_files_guess("controller_realistic_seed5151_trial18.json");
  ASSERT_TRUE(run.loaded);
  const io::ProblemFile& file = run.file;
  const Status status = run.status;
  const Eigen::VectorXd& reference = run.reference;
  const Eigen::VectorXd& mine = run.mine;
  EXPECT_EQ(status, Status::kOptimal);
  EXPECT_EQ(lexicographic_compare(mine, reference), 0)
      << "solver " << mine.transpose() << ", reference " << reference.transpose();
  // From a cold start the same problem is solved exactly.
  Solver cold;
  ASSERT_EQ(cold.solve(file.problem), Status::kOptimal);
  EXPECT_EQ(lexicographic_compare(io::level_violations(file.problem, cold.solution().x), reference),
            0);
}

// Another warm start from a random guess (seed 5151, trial 22 of the same search) ended its last
// level 0.2 % above the optimum at a point whose active set is not optimal; the certificate
// rightly failed there, twice, and the solve restarted cold (Certificate::cold_restart, tested
// below in SolverCertificate.AWarmSolveThatFailsItsCertificateRestartsCold). Since the
// certificate's gradient keeps the residuals within the feasibility tolerance, this start
// reaches the optimum directly; either way it must end there.
TEST(SolverExactness, AWarmStartThatOnceEndedAtANonOptimalActiveSetReachesTheOptimum) {
  const GuessedSolve run = solve_from_the_files_guess("controller_realistic_seed5151_trial22.json");
  ASSERT_TRUE(run.loaded);
  const Status status = run.status;
  const Eigen::VectorXd& reference = run.reference;
  const Eigen::VectorXd& mine = run.mine;
  EXPECT_EQ(status, Status::kOptimal);
  // Not worse; better is allowed: the reference trades rounding-level violations of a level
  // above (as in ControllerRealisticFamilyAgainstTheReference).
  EXPECT_LE(mine[0], 1e-9) << "the bounds hold to the feasibility tolerance";
  EXPECT_LE(lexicographic_compare(mine, reference), 0)
      << "solver " << mine.transpose() << ", reference " << reference.transpose();
  EXPECT_LE(run.certificate, Options{}.certificate_tolerance);
}

// A warm start from a random guess (controller_realistic seed 789, trial 14) ended the last
// level at 5.4025 where the optimum is 5.3738, and said optimal. Three frozen rows of level 3,
// implied by the hard rows to within 2e-11 to 4e-11 of their norms, became hard pivots that
// small as soon as a step moved them: multipliers of 1e11, too noisy to tell which bound should
// leave, and whose rounding the certificate's allowance excused. Implied rows now drift within
// a budget far inside the primal tolerance before they become pivots (docs/hls.md, "Method").
TEST(SolverExactness, NearlyDependentFrozenRowsDoNotCertifyAWrongPoint) {
  const GuessedSolve run = solve_from_the_files_guess("controller_realistic_seed789_trial14.json");
  ASSERT_TRUE(run.loaded);
  EXPECT_EQ(run.status, Status::kOptimal);
  EXPECT_EQ(lexicographic_compare(run.mine, run.reference), 0)
      << "solver " << run.mine.transpose() << ", reference " << run.reference.transpose();
  EXPECT_LE(run.certificate, Options{}.certificate_tolerance);
}

// A cold solve (controller_realistic, seed 5151, trial 42 of a search with other guesses) reached
// level 1's optimum and was refused there: the certificate's gradient dropped the residuals
// within the feasibility tolerance, 1e-9 (1 + |target|), and rows with targets of 1e3 had
// residuals of 1e-6 that weighed as much as the others' 1e-4 (stationarity 2e-2). The gradient
// now takes every working row's residual above rounding (docs/hls.md, "Certificate").
TEST(SolverExactness, AColdSolveIsNotRefusedAtItsOptimum) {
  const GuessedSolve run = solve_fixture("controller_realistic_cold_seed5151_trial42.json", false);
  ASSERT_TRUE(run.loaded);
  ASSERT_EQ(run.status, Status::kOptimal);
  const Eigen::VectorXd& mine = run.mine;
  const Eigen::VectorXd& reference = run.reference;
  EXPECT_EQ(lexicographic_compare(mine, reference), 0)
      << "solver " << mine.transpose() << ", reference " << reference.transpose();
  EXPECT_LE(run.certificate, Options{}.certificate_tolerance);
}

// A square hard block (as many independent rows as variables) seemed to leave nothing to check
// but the multipliers' signs, and skipping stationarity there stopped a cold solve's refusal
// at its optimum (seed 9091, trial 20 of the family test below). But a tiny pivot among those
// rows blocks a direction that is free in fact: this warm start (controller_realistic, seed
// 5151, trial 25 of a search) was then certified at 5.0082 where the optimum is 4.9292. The check
// stays; the warm start's certificate fails and it restarts cold, which reaches the optimum.
TEST(SolverExactness, NoLevelIsCertifiedOnItsSignsAlone) {
  const GuessedSolve run =
      solve_from_the_files_guess("controller_realistic_seed5151_hunt2_trial25.json");
  ASSERT_TRUE(run.loaded);
  EXPECT_EQ(run.status, Status::kOptimal);
  EXPECT_LE(lexicographic_compare(run.mine, run.reference), 0)
      << "solver " << run.mine.transpose() << ", reference " << run.reference.transpose();
  EXPECT_LE(run.certificate, Options{}.certificate_tolerance);
}

// A cold solve (controller_realistic, seed 11, trial 53 of the same search) was refused for a
// level-0 bound 3.7e-9 below its side: the bound had just left the hard block, and the
// refinement step that puts the hard rows back on their targets turned residuals of 7e-13,
// through a hard block with a condition number near 1e4, into a correction that moved it
// unguarded. The correction now stops at the sides of the rows that are not held.
TEST(SolverExactness, TheRefinementStepKeepsRowsThatAreNotHeldInsideTheirSides) {
  const GuessedSolve run = solve_fixture("controller_realistic_cold_seed11_trial53.json", false);
  ASSERT_NO_FATAL_FAILURE(expect_optimal_and_not_worse(run, "cold"));
  EXPECT_LE(run.mine[0], 1e-12) << "the bounds of level 0 hold";
  EXPECT_LE(run.certificate, Options{}.certificate_tolerance);
}

// A warm start from x ~ 30 N(0, 1) (controller_realistic, seed 314, trial 49 of a search) took a
// level-0 bound into the hard block that the other hard rows implied to within 2.4e-10 of its
// norm, just above the dependence tolerance: multipliers of 2e12 times the gradient's scale,
// whose rounding the certificate's allowance excused, and it said optimal at 6.4769 where the
// last level's optimum is 6.4672 (a cold start reaches it). Such an inequality is now skipped,
// not made a pivot (docs/hls.md, "Method").
TEST(SolverExactness, ANearlyImpliedBoundIsNotHeldAsAPivot) {
  const GuessedSolve run = solve_from_the_files_guess("controller_realistic_seed314_trial49.json");
  ASSERT_NO_FATAL_FAILURE(expect_optimal_and_not_worse(run, "warm"));
  EXPECT_LE(run.mine[0], 1e-10) << "the skipped bound drifts by rounding only";
  EXPECT_LE(run.certificate, Options{}.certificate_tolerance);
}

// The controller's last level weighs its contact-force regularization 1e-7 against tasks of
// order 1: where those tasks are held off their targets by a level above, the gradient's scale
// (sum |v_i| ||a_i||) is some 4e4, and the regularization's gradient on a force held at its
// bound, about 1e-5, is 2e-10 of it. A multiplier tolerance of 1e-9 of that scale took it for
// zero: warm starts (Test 2, tick 42 on) kept such bounds active and were certified 3e-7 to 7e-6
// above cold's level violation. The smallest form: level 0 holds x0 <= 1 and x1 >= 0; level 1
// wants 1000 x0 = 1001 (held off by 1 at x0 = 1) and, weakly, 1e-4 x1 = 1e-3. Warm from
// x = (1, 0) with both bounds guessed active, x1 >= 0 has a multiplier of 1e-4 * 1e-3 = 1e-7 of
// the wrong sign, 1e-10 of the gradient's scale (1e3); leaving it takes x1 to 10 and ||v_1||
// from sqrt(1 + 1e-6) to 1 (5e-7 relative), which is where a cold start ends. With the tolerance
// at 1e-9 the warm start stopped at x = (1, 0), certified (docs/hls.md, "Method", Leaving).
TEST(SolverExactness, AWeakRowsGradientStillReleasesABound) {
  Problem problem;
  problem.num_variables = 2;
  problem.levels.resize(2);
  Level& bounds = problem.levels[0];
  bounds.resize(0, 2, 2);
  bounds.bounds.index << 0, 1;
  bounds.bounds.lower << -kInfinity, 0.0;
  bounds.bounds.upper << 1.0, kInfinity;
  Level& tasks = problem.levels[1];
  tasks.resize(2, 2);
  tasks.A << 1000.0, 0.0, 0.0, 1e-4;
  tasks.lower << 1001.0, 1e-3;
  tasks.upper = tasks.lower;
  tasks.damping = 1e-8;  // as the controller's last level
  const Eigen::VectorXd guess = Eigen::Vector2d(1.0, 0.0);
  ActiveSet active(2);
  active[0].bounds = {ActiveState::kUpper, ActiveState::kLower};
  active[1].general = {ActiveState::kEquality, ActiveState::kEquality};
  Solver cold, warm;
  ASSERT_EQ(cold.solve(problem), Status::kOptimal);
  ASSERT_EQ(warm.solve(problem, WarmStart{&guess, &active}), Status::kOptimal);
  for (const Solver* solver : {&cold, &warm}) {
    const char* start = solver == &cold ? "cold" : "warm";
    const Eigen::VectorXd& x = solver->solution().x;
    const Eigen::VectorXd v = io::level_violations(problem, x);
    EXPECT_LE(v[0], 1e-12) << start;
    EXPECT_EQ(first_difference(v, Eigen::Vector2d(0.0, 1.0)), -1)
        << start << ": level 1 at " << v[1] << ", x = " << x.transpose();
    EXPECT_NEAR(x[1], 10.0, 1e-6) << start;
  }
}

// A warm start (controller_realistic, seed 9033, trial 2 of a search from x ~ 3 N(0, 1)) with
// the multiplier tolerance at 1e-12 and no allowance for the multipliers' rounding: at level 2 a
// level-0 bound had a wrong sign of 1.27e-11 of the gradient's scale where the multipliers'
// scale was 5.8e4 times the gradient's (the sign was two units of roundoff of it). Released, the
// bound came back at the next step, and the level cycled until the iteration cap and a cold
// restart. A wrong sign within the multipliers' rounding releases nothing (docs/hls.md,
// "Method", Leaving).
TEST(SolverExactness, AWrongSignWithinTheMultipliersRoundingReleasesNothing) {
  const io::ProblemFile file = io::read_problem_file(std::string(POISE_HLS_FIXTURES_DIR) +
                                                     "/controller_realistic_seed9033_trial2.json");
  ASSERT_TRUE(file.solution.has_value() && file.solution_guess.has_value());
  Solver solver;
  ASSERT_EQ(solver.solve(file.problem, WarmStart{&*file.solution_guess, nullptr}),
            Status::kOptimal);
  EXPECT_FALSE(solver.solution().certificate.cold_restart);
  EXPECT_LE(solver.solution().iterations, 100);
  const Eigen::VectorXd mine = io::level_violations(file.problem, solver.solution().x);
  const Eigen::VectorXd reference = io::level_violations(file.problem, *file.solution);
  EXPECT_LE(lexicographic_compare(mine, reference), 0)
      << "solver " << mine.transpose() << ", reference " << reference.transpose();
}

// A cold solve (controller_realistic, seed 2718, trial 24) took a step with |p| = 1e13 and a
// step length of 2.4e-15, where two bounds' steps differed by 4e-17: a tie under the fixed
// 1e-12, broken for the steeper row, and the other bound was crossed by 3.5e-4. The next level
// held it there and was refused. Ties are now a distance along p (docs/hls.md, "Method").
TEST(SolverExactness, ATieInTheRatioTestNeverCrossesABound) {
  const GuessedSolve run = solve_fixture("controller_realistic_cold_seed2718_trial24.json", false);
  ASSERT_NO_FATAL_FAILURE(expect_optimal_and_not_worse(run, "cold"));
  EXPECT_LE(run.mine[0], 1e-12) << "the bounds of level 0 hold";
  EXPECT_LE(run.certificate, Options{}.certificate_tolerance);
}

// controller_realistic, seed 8, trial 58, refused cold and from both guesses of its search: level
// 1 ended with one of its inequalities 3.5e-7 beyond a side of 456, inside the feasibility
// tolerance (4.6e-7) with which its own iterations treat the rows, and level 2's certificate
// counted that as a primal violation of 2.6e-11 (> 1e-11). A row that is not held is now inside
// its sides within that tolerance for the certificate too.
TEST(SolverExactness, ARowInsideItsLevelsToleranceDoesNotRefuseTheNextLevel) {
  expect_certified_from_both_starts("controller_realistic_seed8_trial58.json");
}

// controller_realistic, seed 24, trial 5, refused cold and warm: at the last level the hard
// block was square (28 rows, 28 variables) with two small pivots (a frozen row's 7.6e-7, a
// bound's 1.8e-8) whose product made it so ill-conditioned that its multipliers (8e13) were
// noise, and no refactorization could certify it. The refactorization after a failed check now
// treats rows implied to within 1e-6 of their norms as dependent, and the level continues to
// the optimum (16.4123; it had stopped at 16.4199).
TEST(SolverExactness, AnIllConditionedHardBlockIsRebuiltWithoutItsNearlyDependentRows) {
  expect_certified_from_both_starts("controller_realistic_seed24_trial5.json");
}

// Open, so disabled (docs/hls.md, "Exactness"): a controller-realistic problem perturbed by 1e-3
// (seed 507, trial 35 of a random search that warm-starts each problem from its unperturbed
// copy's solution) is refused from every start: level 1's certificate
// finds a gradient of 1.7e-6 in the working rows' free directions (stationarity 3.2e-4), made
// of six rows' residuals of 3e-9 to 1e-8 that the least-squares step counts and the gradient
// drops as rounding (below kResidualRounding (|t| + ||a|| ||x||), 5e-8 there). The solver is
// lexicographically better than the reference at level 1 (0.066 against 0.21).
TEST(SolverExactness, DISABLED_APerturbedProblemIsSolvedAtLevelOne) {
  for (const bool from_guess : {false, true}) {
    const GuessedSolve run =
        solve_fixture("controller_realistic_perturbed_seed507_trial35.json", from_guess);
    ASSERT_NO_FATAL_FAILURE(expect_optimal_and_not_worse(run, from_guess ? "warm" : "cold"));
  }
}

// The reference cascade can leave a level's optimum within its tolerances and gain below it:
// on this medium-family problem (random_problem(30, 5, 20, 10), seed 755 trial 24; the file's
// solution is the reference's) its x ends level 1 9.4e-9 below the level's optimum, inside the
// comparison's kAgree, and level 2 1e-6 below the solver's, which then looked worse. The solver
// keeps level 1 at its optimum (the two-level problem's, on which both agree), and only the
// levels down to the one the reference left are compared (comparable_levels).
TEST(SolverExactness, AReferenceThatLeavesALevelsOptimumJudgesOnlyTheLevelsAboveIt) {
  const io::ProblemFile file =
      io::read_problem_file(std::string(POISE_HLS_FIXTURES_DIR) + "/medium_seed755_trial24.json");
  ASSERT_TRUE(file.solution.has_value());
  Problem two_levels = file.problem;
  two_levels.levels.resize(2);
  Solver solver;
  ASSERT_EQ(solver.solve(two_levels), Status::kOptimal);
  const Eigen::VectorXd optimum = io::level_violations(two_levels, solver.solution().x);
  const auto ref = reference_cascade(two_levels);
  ASSERT_TRUE(ref.converged);
  EXPECT_NEAR(ref.level_violation[1], optimum[1], 1e-12 * optimum[1]);
  const Eigen::VectorXd theirs = io::level_violations(file.problem, *file.solution);
  EXPECT_LT(theirs[1], optimum[1] * (1.0 - 1e-9));  // the reference left level 1's optimum
  EXPECT_EQ(comparable_levels(theirs.head(2), optimum), 2);
  ASSERT_EQ(solver.solve(file.problem), Status::kOptimal);
  const Eigen::VectorXd mine = io::level_violations(file.problem, solver.solution().x);
  EXPECT_NEAR(mine[1], optimum[1], 1e-12 * optimum[1]);
  EXPECT_EQ(lexicographic_compare(mine.head(2), theirs.head(2)), 0);
  EXPECT_EQ(lexicographic_compare(mine, theirs), 1);  // judged on all levels, it looks worse
}

#if defined(__SANITIZE_ADDRESS__)
constexpr int kTrials = 6;
#else
constexpr int kTrials = 30;
#endif

// The controller-realistic family (random_problems.hpp): many l = u bounds, all-zero, duplicate
// and dependent rows, row norms from 0.02 to 600, a row independent by 1e-11 only. Cold and
// warm from a random guess, the solver must never be lexicographically worse than the reference
// while saying optimal; a refusal (certificate_failed) is allowed but must stay rare (there was
// one cold solve here, trial 20, a square, ill-conditioned hard block with multipliers of 1e15,
// before the rebuild that treats nearly dependent rows as dependent, docs/hls.md; none since). The
// reference may be the worse of the two (it is a plain textbook method that trades
// rounding-level violations of a level above).
TEST(SolverExactness, ControllerRealisticFamilyAgainstTheReference) {
  ProblemGenerator gen(9091);
  Solver solver;
  int refused = 0, reference_worse = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Problem problem = gen.controller_realistic(12, 6, 10);
    Eigen::VectorXd guess(problem.num_variables);
    for (int j = 0; j < guess.size(); ++j)
      guess[j] = 3.0 * gen.normal();
    const auto ref = reference_cascade(problem);
    const Eigen::VectorXd theirs = io::level_violations(problem, ref.x);
    for (const bool warm : {false, true}) {
      const Status status =
          warm ? solver.solve(problem, WarmStart{&guess, nullptr}) : solver.solve(problem);
      if (status == Status::kCertificateFailed) {
        ++refused;
        continue;
      }
      ASSERT_EQ(status, Status::kOptimal) << "trial " << trial;
      const Eigen::VectorXd mine = io::level_violations(problem, solver.solution().x);
      const int order = compare_with_reference(mine, theirs, ref.level_violation);
      ASSERT_LE(order, 0) << "trial " << trial << (warm ? " warm" : " cold") << ": solver "
                          << mine.transpose() << ", reference " << theirs.transpose();
      reference_worse += order < 0;
    }
  }
  EXPECT_LE(refused, kTrials / 10);
  RecordProperty("refused", refused);
  RecordProperty("reference_worse", reference_worse);  // often: rounding-level trades
}

// A certificate that cannot be met (tolerance 0 on the primal residual: rounding alone breaks it
// on these problems) never yields `optimal`.
TEST(SolverCertificate, AnUnmetCertificateIsNeverCalledOptimal) {
  ProblemGenerator gen(77);
  Options strict;
  strict.primal_tolerance = 0.0;
  strict.certificate_tolerance = 0.0;
  Solver solver(strict);
  int refused = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const Problem problem = gen.controller_realistic(12, 6, 10);
    const Status status = solver.solve(problem);
    const Certificate& c = solver.solution().certificate;
    if (status == Status::kOptimal) {
      EXPECT_EQ(c.worst(), 0.0) << "trial " << trial;
    } else {
      EXPECT_EQ(status, Status::kCertificateFailed);
      EXPECT_GT(c.worst(), 0.0);
      EXPECT_TRUE(solver.solution().x.allFinite());
      ++refused;
    }
  }
  EXPECT_GT(refused, 0) << "rounding should break a zero tolerance on some of these problems";
}

// A warm solve whose certificate fails twice starts again cold (the path the method's argument
// covers) before it may refuse. With a certificate no solve can meet, every refused warm solve
// must have restarted, and its iterations count both attempts.
TEST(SolverCertificate, AWarmSolveThatFailsItsCertificateRestartsCold) {
  ProblemGenerator gen(78);
  Options strict;
  strict.primal_tolerance = 0.0;
  strict.certificate_tolerance = 0.0;
  Solver warm(strict), cold(strict);
  int refused = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const Problem problem = gen.controller_realistic(12, 6, 10);
    Eigen::VectorXd guess(problem.num_variables);
    for (int j = 0; j < guess.size(); ++j)
      guess[j] = 3.0 * gen.normal();
    const Status status = warm.solve(problem, WarmStart{&guess, nullptr});
    if (status != Status::kCertificateFailed) {
      EXPECT_FALSE(warm.solution().certificate.cold_restart) << "trial " << trial;
      continue;
    }
    ++refused;
    EXPECT_TRUE(warm.solution().certificate.cold_restart) << "trial " << trial;
    ASSERT_EQ(cold.solve(problem), Status::kCertificateFailed) << "trial " << trial;
    EXPECT_FALSE(cold.solution().certificate.cold_restart) << "a cold solve never restarts";
    EXPECT_GE(warm.solution().iterations, cold.solution().iterations) << "trial " << trial;
  }
  EXPECT_GT(refused, 0) << "rounding should break a zero tolerance on some of these problems";
}

// With the last level damped (as the controller does), x is unique: warm starts from anywhere
// give cold's x, and x matches the reference cascade's (which has the same mu^2 ||x||^2 term).
// (Damping a level above the last changes which x the levels below start from: the solver
// holds that level's rows at their values, the reference only at their violations.)
TEST(SolverDamping, WarmColdAndReferenceGiveTheSameX) {
  ProblemGenerator gen(31);
  Solver cold, warm;
  for (int trial = 0; trial < 40; ++trial) {
    Problem problem = gen.random_problem(8, 3, 6, 3);
    problem.levels.back().damping = 1e-3;
    ASSERT_EQ(cold.solve(problem), Status::kOptimal);
    Eigen::VectorXd guess(problem.num_variables);
    for (int j = 0; j < guess.size(); ++j)
      guess[j] = 3.0 * gen.normal();
    ASSERT_EQ(warm.solve(problem, WarmStart{&guess, nullptr}), Status::kOptimal);
    const Eigen::VectorXd& x = cold.solution().x;
    EXPECT_LE((warm.solution().x - x).norm(), 1e-7 * (1.0 + x.norm())) << "trial " << trial;
    const auto ref = reference_cascade(problem);
    if (ref.converged) {
      EXPECT_LE((ref.x - x).norm(), 1e-6 * (1.0 + x.norm())) << "trial " << trial;
    }
  }
}

// The damped last level keeps one QR of its rows and appends to it the column that a hard row
// frees when it leaves (docs/hls.md, "Method"). Warm starts that guess every bound active at
// level 0, at a point that satisfies level 1, make bounds leave during the last level, one after
// the other; warm, cold and the reference cascade must still give the same (unique, damped) x.
TEST(SolverDamping, BoundsLeavingDuringTheDampedLastLevel) {
  ProblemGenerator gen(57);
  Options options;
  options.check_invariants = true;
  Solver cold(options), warm(options);
  int leaving_trials = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 6 + trial % 7;
    Problem problem;
    problem.num_variables = n;
    problem.levels.resize(3);
    Level& bounds = problem.levels[0];
    bounds.resize(0, n, n);
    for (int j = 0; j < n; ++j) {
      bounds.bounds.index[j] = j;
      bounds.bounds.lower[j] = -1.0;
      bounds.bounds.upper[j] = 1.0;
    }
    // Guess: every bound active, at the side of a random sign; level 1 holds there.
    Eigen::VectorXd guess(n);
    ActiveSet active(3);
    active[0].bounds.assign(n, ActiveState::kUpper);
    for (int j = 0; j < n; ++j) {
      const bool upper = gen.normal() > 0.0;
      active[0].bounds[j] = upper ? ActiveState::kUpper : ActiveState::kLower;
      guess[j] = upper ? 1.0 : -1.0;
    }
    active[1].general.assign(2, ActiveState::kEquality);
    Level& equalities = problem.levels[1];
    equalities.resize(2, n);
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < n; ++j)
        equalities.A(i, j) = gen.normal();
      equalities.lower[i] = equalities.upper[i] = equalities.A.row(i).dot(guess);
    }
    Level& tasks = problem.levels[2];
    tasks.resize(n + 4, n);
    for (int i = 0; i < tasks.rows(); ++i) {
      for (int j = 0; j < n; ++j)
        tasks.A(i, j) = gen.normal();
      tasks.lower[i] = tasks.upper[i] = 0.8 * gen.normal();
    }
    tasks.damping = 1e-6;
    ASSERT_EQ(cold.solve(problem), Status::kOptimal) << "trial " << trial;
    active[2].general.assign(tasks.rows(), ActiveState::kEquality);
    ASSERT_EQ(warm.solve(problem, WarmStart{&guess, &active}), Status::kOptimal)
        << "trial " << trial;
    if (warm.solution().iterations > 0)
      ++leaving_trials;
    // An inexact factorization would show as a failed first certificate (then repaired).
    EXPECT_EQ(warm.solution().certificate.refactorizations, 0) << "trial " << trial;
    const Eigen::VectorXd& x = cold.solution().x;
    EXPECT_LE((warm.solution().x - x).norm(), 1e-8 * (1.0 + x.norm())) << "trial " << trial;
    const auto ref = reference_cascade(problem);
    if (ref.converged) {
      EXPECT_LE((ref.x - x).norm(), 1e-6 * (1.0 + x.norm())) << "trial " << trial;
    }
  }
  EXPECT_GE(leaving_trials, 30);  // the family does exercise bounds leaving
}

// A soak tick (poise soak --seed 49, 6.685 s) warm-started from the previous tick's solution
// took 206 iterations where a cold start takes 28: the problem had changed (a new step in the
// preview), and the guessed active set is left one row per iteration. With the controller's
// cap of 200 it ended at iteration_limit. A warm start that reaches the cap is now solved again
// cold, with a budget of its own.
TEST(SolverWarmStart, AGuessFarFromTheOptimumGivesWayToAColdStart) {
  const io::ProblemFile file = io::read_problem_file(std::string(POISE_HLS_FIXTURES_DIR) +
                                                     "/soak_seed49_tick_001337_from_001336.json");
  ASSERT_TRUE(file.solution_guess.has_value());
  ASSERT_TRUE(file.active_set.has_value());
  Options options;
  options.max_iterations = 200;  // the controller's (wbc::ControllerConfig)
  Solver warm(options), cold(options);
  const WarmStart guess{&*file.solution_guess, &*file.active_set};
  ASSERT_EQ(warm.solve(file.problem, guess), Status::kOptimal);
  EXPECT_TRUE(warm.solution().certificate.cold_restart);
  EXPECT_LE(warm.solution().iterations, 2 * options.max_iterations) << "one cap per attempt";
  ASSERT_EQ(cold.solve(file.problem), Status::kOptimal);
  const Eigen::VectorXd vw = io::level_violations(file.problem, warm.solution().x);
  const Eigen::VectorXd vc = io::level_violations(file.problem, cold.solution().x);
  EXPECT_EQ(first_difference(vw, vc), -1)
      << "warm " << vw.transpose() << ", cold " << vc.transpose();
  // A warm start that finishes within the cap is not restarted.
  Solver quick(options);
  ASSERT_EQ(quick.solve(file.problem, cold.solution()), Status::kOptimal);
  EXPECT_FALSE(quick.solution().certificate.cold_restart);
}

// A solve stopped by its iteration budget: the levels it reports certified are those of the
// full solve (their violations agree with it and with the reference), their rows hold at the x
// returned (the certificate's primal residual), and it made no more changes than the budget.
TEST(SolverBudget, AnIterationBudgetKeepsTheLevelsCertifiedSoFar) {
  ProblemGenerator gen(4242);
  int stopped = 0, partial = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Problem problem = gen.controller_realistic(12, 6, 10);
    Solver full;
    if (full.solve(problem) != Status::kOptimal)
      continue;
    const Eigen::VectorXd optimum = io::level_violations(problem, full.solution().x);
    const auto ref = reference_cascade(problem);
    const Eigen::VectorXd theirs = io::level_violations(problem, ref.x);
    const int needed = full.solution().iterations;
    for (int budget = 1; budget < needed; budget += std::max(1, needed / 5)) {
      Options options;
      options.iteration_budget = budget;
      Solver solver(options);
      ASSERT_EQ(solver.solve(problem), Status::kBudget)
          << "trial " << trial << " budget " << budget;
      const Solution& s = solver.solution();
      ++stopped;
      EXPECT_EQ(s.status, Status::kBudget);
      EXPECT_LE(s.iterations, budget);
      ASSERT_GE(s.certified_levels, 0);
      ASSERT_LT(s.certified_levels, problem.num_levels());
      EXPECT_LE(s.certificate.primal, options.primal_tolerance) << "trial " << trial;
      ASSERT_TRUE(s.x.allFinite());
      const int c = s.certified_levels;
      partial += c > 0;
      const Eigen::VectorXd mine = io::level_violations(problem, s.x);
      EXPECT_EQ(first_difference(mine.head(c), optimum.head(c)), -1)
          << "trial " << trial << " budget " << budget << ": " << mine.transpose() << " against "
          << optimum.transpose();
      if (ref.converged) {
        EXPECT_LE(compare_with_reference(mine.head(c), theirs.head(c), ref.level_violation.head(c)),
                  0)
            << "trial " << trial << " budget " << budget;
      }
    }
  }
  EXPECT_GT(stopped, 40);
  EXPECT_GT(partial, 10) << "budgets that stop after some levels are certified";
}

// A time budget that has run out before the solve began: the clock is read at each level's
// start, so the solve stops there, certified up to that level.
TEST(SolverBudget, AnExpiredDeadlineStopsAtTheNextLevel) {
  ProblemGenerator gen(515);
  const Problem problem = gen.controller_realistic(12, 6, 10);
  Options options;
  options.time_budget = 1e-12;
  Solver solver(options);
  ASSERT_EQ(solver.solve(problem), Status::kBudget);
  EXPECT_LE(solver.solution().certified_levels, 1);
  // Level 0 may make a few changes before its first clock read (every few iterations).
  EXPECT_LE(solver.solution().iterations, 8);
  EXPECT_LE(solver.solution().certificate.primal, options.primal_tolerance);
}

// The recorded soak tick whose warm start reaches the cap (above): a budget that ends inside the
// cold restart returns whichever attempt certified more levels, so a larger budget never
// certifies fewer levels than the warm attempt alone.
TEST(SolverBudget, ACapAndABudgetKeepTheAttemptWithMoreCertifiedLevels) {
  const io::ProblemFile file = io::read_problem_file(std::string(POISE_HLS_FIXTURES_DIR) +
                                                     "/soak_seed49_tick_001337_from_001336.json");
  const WarmStart guess{&*file.solution_guess, &*file.active_set};
  Options options;
  options.max_iterations = 200;
  options.iteration_budget = 200;  // the warm attempt alone
  Solver warm_only(options);
  ASSERT_EQ(warm_only.solve(file.problem, guess), Status::kBudget);
  EXPECT_FALSE(warm_only.solution().certificate.cold_restart);
  Solver cold(options);
  ASSERT_EQ(cold.solve(file.problem), Status::kOptimal);
  const Eigen::VectorXd optimum = io::level_violations(file.problem, cold.solution().x);
  for (const int budget : {205, 215, 230}) {
    options.iteration_budget = budget;
    Solver solver(options);
    const Status status = solver.solve(file.problem, guess);
    const Solution& s = solver.solution();
    EXPECT_TRUE(s.certificate.cold_restart);
    EXPECT_LE(s.iterations, budget);
    if (status == Status::kOptimal)
      continue;
    ASSERT_EQ(status, Status::kBudget) << budget;
    EXPECT_GE(s.certified_levels, warm_only.solution().certified_levels) << budget;
    const int c = s.certified_levels;
    const Eigen::VectorXd mine = io::level_violations(file.problem, s.x);
    EXPECT_EQ(first_difference(mine.head(c), optimum.head(c)), -1) << budget;
    EXPECT_LE(s.certificate.primal, options.primal_tolerance) << budget;
  }
}

}  // namespace
}  // namespace poise::hls
