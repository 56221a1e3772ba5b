// Problem validation: every bad input throws std::invalid_argument naming level, row and field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "poise/hls/solver.hpp"

namespace poise::hls {
namespace {

Problem small_problem() {
  Problem p;
  p.num_variables = 3;
  Level l0;
  l0.resize(2, 3, 1);
  l0.A << 1, 0, 0, 0, 1, 1;
  l0.lower << 0, -1;
  l0.upper << 1, 1;
  l0.bounds.index << 2;
  l0.bounds.lower << -1;
  l0.bounds.upper << 1;
  p.levels.push_back(l0);
  Level l1;
  l1.resize(1, 3);
  l1.A << 1, 1, 1;
  l1.lower << 2;
  l1.upper << 2;
  p.levels.push_back(l1);
  return p;
}

// Expects validate() and solve() to throw std::invalid_argument whose message contains every
// fragment.
void expect_rejected(const Problem& p, std::initializer_list<const char*> fragments) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    try {
      if (attempt == 0) {
        p.validate();
      } else {
        Solver solver;
        solver.solve(p);
      }
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      for (const char* fragment : fragments) {
        EXPECT_NE(message.find(fragment), std::string::npos)
            << "message '" << message << "' lacks '" << fragment << "'";
      }
    }
  }
}

TEST(ProblemValidate, AcceptsAWellFormedProblem) {
  EXPECT_NO_THROW(small_problem().validate());
}

TEST(ProblemValidate, ResizeMakesInertRows) {
  Level l;
  l.resize(2, 4, 3);
  EXPECT_EQ(l.rows(), 2);
  EXPECT_EQ(l.A.cols(), 4);
  EXPECT_EQ(l.bounds.size(), 3);
  EXPECT_TRUE(std::isinf(l.lower[1]) && l.lower[1] < 0);
  EXPECT_TRUE(std::isinf(l.bounds.upper[2]) && l.bounds.upper[2] > 0);
}

TEST(ProblemValidate, RejectsMismatchedSizes) {
  Problem p = small_problem();
  p.levels[1].A.resize(1, 4);
  p.levels[1].A.setOnes();
  expect_rejected(p, {"level 1", "'A'", "columns"});
  p = small_problem();
  p.levels[0].lower.resize(3);
  expect_rejected(p, {"level 0", "'lower'", "size"});
  p = small_problem();
  p.levels[0].upper.resize(1);
  expect_rejected(p, {"level 0", "'upper'", "size"});
  p = small_problem();
  p.levels[0].bounds.lower.resize(2);
  expect_rejected(p, {"level 0", "bounds.lower"});
}

TEST(ProblemValidate, RejectsLowerAboveUpper) {
  Problem p = small_problem();
  p.levels[0].lower[1] = 2.0;
  expect_rejected(p, {"level 0", "general row 1", "'lower'", "'upper'"});
  p = small_problem();
  p.levels[0].bounds.lower[0] = 3.0;
  expect_rejected(p, {"level 0", "bound row 0", "'lower'"});
}

TEST(ProblemValidate, RejectsNaNAndInfiniteCoefficients) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Problem p = small_problem();
  p.levels[1].A(0, 2) = nan;
  expect_rejected(p, {"level 1", "general row 0", "'A' column 2"});
  p = small_problem();
  p.levels[0].A(1, 0) = kInfinity;
  expect_rejected(p, {"level 0", "general row 1", "'A'"});
  p = small_problem();
  p.levels[0].upper[0] = nan;
  expect_rejected(p, {"level 0", "general row 0", "'upper'", "NaN"});
  p = small_problem();
  p.levels[0].bounds.lower[0] = nan;
  expect_rejected(p, {"level 0", "bound row 0", "'lower'", "NaN"});
  p = small_problem();
  p.levels[0].lower[0] = kInfinity;
  p.levels[0].upper[0] = kInfinity;
  expect_rejected(p, {"level 0", "general row 0", "'lower'", "+inf"});
  p = small_problem();
  p.levels[1].damping = nan;
  expect_rejected(p, {"level 1", "damping"});
}

TEST(ProblemValidate, RejectsBoundIndexOutOfRange) {
  Problem p = small_problem();
  p.levels[0].bounds.index[0] = 3;
  expect_rejected(p, {"level 0", "bound row 0", "bounds.index", "3"});
  p.levels[0].bounds.index[0] = -1;
  expect_rejected(p, {"level 0", "bound row 0", "bounds.index"});
}

TEST(ProblemValidate, RejectsWarmStartOfWrongSizeGracefully) {
  const Problem p = small_problem();
  Solver solver;
  Eigen::VectorXd bad_x = Eigen::VectorXd::Ones(7);
  ActiveSet bad_active(5);
  WarmStart guess;
  guess.x = &bad_x;
  guess.active = &bad_active;
  EXPECT_EQ(solver.solve(p, guess), Status::kOptimal);
  EXPECT_NEAR(solver.solution().level_violation[1], 0.0, 1e-9);
}

TEST(StatusNames, AreDistinct) {
  EXPECT_STREQ(to_string(Status::kOptimal), "optimal");
  EXPECT_STREQ(to_string(ActiveState::kUpper), "upper");
}

}  // namespace
}  // namespace poise::hls
