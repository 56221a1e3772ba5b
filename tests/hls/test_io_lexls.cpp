// LexLS text files: hand-written files against hand-built problems, round trips, broken inputs.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "test_io_support.hpp"

namespace poise::hls::io {
namespace {

using testing::random_file;
using testing::same_file;
using testing::same_problem;
using testing::throws_with;

ProblemFile parse(const std::string& text) {
  std::istringstream in(text);
  return read_lexls(in, "test.dat");
}

std::string to_text(const ProblemFile& file) {
  std::ostringstream out;
  write_lexls(out, file);
  return out.str();
}

// Header fields in any order, comments, numbers split across lines, CRLF line ends, "+" signs,
// "#OBJECTIVE1" without a space, 1e12 and beyond as infinity.
TEST(HlsIoLexls, ReadsLenientLayout) {
  const std::string text =
      "# a comment\r\n"
      "#nVar\r\n2\r\n"
      "#HierType\n210\n"
      "\n"
      "#nObj\n2\n#nCtr\n2 2\n#ObjType\n100 200\n"
      "#OBJECTIVE 0\n"
      "1 -1e12 +3 2\n"
      "2 0\n 1 1\n"
      "#OBJECTIVE1\n"
      "# rows may be split anywhere\n"
      "1 2 0.5 1e15 1 0.25\n"
      "-0.75 -4 1 0\n"
      "#Solution 1 2\n";
  const ProblemFile file = parse(text);
  Problem expected;
  expected.num_variables = 2;
  expected.levels.resize(2);
  expected.levels[0].resize(0, 2, 2);
  expected.levels[0].bounds.index << 0, 1;
  expected.levels[0].bounds.lower << -kInfinity, 0;
  expected.levels[0].bounds.upper << 3, 1;
  expected.levels[1].resize(2, 2);
  expected.levels[1].A << 1, 2, 0.25, -0.75;
  expected.levels[1].lower << 0.5, -4;
  expected.levels[1].upper << kInfinity, 1;
  EXPECT_TRUE(same_problem(file.problem, expected));
  ASSERT_TRUE(file.active_set.has_value());
  const std::vector<ActiveState> bounds_states = {ActiveState::kUpper, ActiveState::kLower};
  const std::vector<ActiveState> general_states = {ActiveState::kLower, ActiveState::kInactive};
  EXPECT_EQ((*file.active_set)[0].bounds, bounds_states);
  EXPECT_TRUE((*file.active_set)[0].general.empty());
  EXPECT_EQ((*file.active_set)[1].general, general_states);
  ASSERT_TRUE(file.solution.has_value());
  EXPECT_EQ(*file.solution, Eigen::Vector2d(1, 2));
  EXPECT_FALSE(file.solution_guess.has_value());
}

// #HierType 100: one right-hand side per row, an equality.
TEST(HlsIoLexls, ReadsEqualityHierarchy) {
  const ProblemFile file = parse(
      "#HierType\n100\n#nVar\n3\n#nObj\n2\n#nCtr\n1 1\n#ObjType\n200 200\n"
      "#OBJECTIVE 0\n1 1 1 3\n#OBJECTIVE 1\n1 -1 0 0.5\n#SolGuess\n0 0 0\n");
  ASSERT_EQ(file.problem.num_levels(), 2);
  EXPECT_EQ(file.problem.levels[0].lower[0], 3.0);
  EXPECT_EQ(file.problem.levels[0].upper[0], 3.0);
  EXPECT_EQ(file.problem.levels[1].lower[0], 0.5);
  EXPECT_EQ(file.problem.levels[1].upper[0], 0.5);
  EXPECT_EQ(file.problem.levels[1].A(0, 1), -1.0);
  EXPECT_FALSE(file.active_set.has_value());
  EXPECT_TRUE(file.solution_guess.has_value());
  // Written back as 100 again, and the text is stable.
  const std::string text = to_text(file);
  EXPECT_NE(text.find("#HierType\n100\n"), std::string::npos);
  EXPECT_TRUE(same_file(parse(text), file));
}

// Problem -> LexLS -> Problem is exact for every problem the format can hold directly, and the
// writer's text is a fixed point (LexLS -> Problem -> LexLS gives the same text).
TEST(HlsIoLexls, RoundTripIsExact) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    testing::RandomShape shape;
    shape.lexls_compatible = true;
    shape.with_active_set = trial % 3 != 0;
    shape.with_vectors = trial % 2 == 0;
    const ProblemFile original = random_file(rng, shape);
    const std::string text = to_text(original);
    const ProblemFile back = parse(text);
    ASSERT_TRUE(same_file(original, back)) << text;
    EXPECT_EQ(to_text(back), text);
  }
}

// Bounds the format cannot hold as bounds (level 0 mixed with rows, or deeper levels) become
// unit rows: a different representation with the same meaning, checked through the violations
// at random points.
TEST(HlsIoLexls, BoundsOutsideLevelZeroKeepTheirMeaning) {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 100; ++trial) {
    const ProblemFile original = random_file(rng, {});
    const ProblemFile back = parse(to_text(original));
    ASSERT_EQ(back.problem.num_levels(), original.problem.num_levels());
    for (int sample = 0; sample < 5; ++sample) {
      const Eigen::VectorXd x = Eigen::VectorXd::Random(original.problem.num_variables) * 3.0;
      const Eigen::VectorXd expected = level_violations(original.problem, x);
      const Eigen::VectorXd got = level_violations(back.problem, x);
      ASSERT_TRUE(got.isApprox(expected, 1e-12) || (got - expected).norm() < 1e-12);
    }
    for (int k = 0; k < original.problem.num_levels(); ++k) {
      EXPECT_EQ(back.problem.levels[k].damping, original.problem.levels[k].damping);
    }
    ASSERT_TRUE(back.active_set.has_value());
    for (int k = 0; k < original.problem.num_levels(); ++k) {
      // row order: the level's general rows, then its bounds
      std::vector<ActiveState> all = (*original.active_set)[k].general;
      const auto& b = (*original.active_set)[k].bounds;
      all.insert(all.end(), b.begin(), b.end());
      const auto& got = (*back.active_set)[k];
      std::vector<ActiveState> got_all = got.general;
      got_all.insert(got_all.end(), got.bounds.begin(), got.bounds.end());
      EXPECT_EQ(got_all, all);
    }
  }
}

// The example shipped in examples/ reads into the problem its comment describes.
TEST(HlsIoLexls, ReadsTheShippedExample) {
  const ProblemFile file = read_problem_file(POISE_EXAMPLES_DIR "/limits.dat");
  ASSERT_EQ(file.problem.num_variables, 3);
  ASSERT_EQ(file.problem.num_levels(), 3);
  EXPECT_EQ(file.problem.levels[0].bounds.size(), 3);
  EXPECT_EQ(file.problem.levels[0].bounds.lower[2], -kInfinity);
  EXPECT_EQ(file.problem.levels[1].upper[0], kInfinity);
  ASSERT_TRUE(file.solution.has_value());
  // the stated solution has the violations the comment gives
  const Eigen::VectorXd v = level_violations(file.problem, *file.solution);
  EXPECT_NEAR(v[0], 0.0, 1e-15);
  EXPECT_NEAR(v[1], std::sqrt(0.125), 1e-15);
}

const std::string kHeader2 = "#HierType\n200\n#nVar\n2\n#nObj\n2\n#nCtr\n1 1\n#ObjType\n200 200\n";

struct BrokenInput {
  std::string text;
  const char* expected;  // part of the error message
};

// Every broken input is rejected with the source, the line where it helps, and what was expected.
TEST(HlsIoLexls, RejectsBrokenInputs) {
  const std::string body = "#OBJECTIVE 0\n1 1 0 1\n#OBJECTIVE 1\n1 0 -1 1\n";
  const BrokenInput cases[] = {
      {"", "test.dat: missing section #HierType"},
      {"1 2 3\n#nVar\n2\n", "test.dat:1: numbers before the first #Section header"},
      {"#HierType\n300\n#nVar\n2\n", "test.dat:1: #HierType: expected 100, 200 or 210, got 300"},
      {"#HierType\n200\n#nObj\n2\n", "missing section #nVar"},
      {"#HierType\n200\n#nVar\n2.5\n", "test.dat:4: expected the number of variables"},
      {"#HierType\n200\n#nVar\n2\n#nVar\n2\n", "test.dat:5: duplicate #nVar (first at line 3)"},
      {"#HierType\n200\n#nVar\n2\n3\n",
       "#nVar: expected 1 number (the number of variables), got 2"},
      {"#HierType\n200\n#nVar\n2\n#nObj\n2\n#nCtr\n1\n#ObjType\n200 200\n" + body,
       "test.dat:7: #nCtr: expected 2 row counts (one per level, #nObj), got 1"},
      {"#HierType\n200\n#nVar\n2\n#nObj\n2\n#nCtr\n1 1\n#ObjType\n200 100\n" + body,
       "#ObjType: level 1: simple bounds (100) are only allowed as the first level"},
      {"#HierType\n200\n#nVar\n2\n#nObj\n2\n#nCtr\n1 1\n#ObjType\n200 300\n" + body,
       "#ObjType: level 1: expected 100 or 200, got 300"},
      {kHeader2 + "#OBJECTIVE 0\n1 1 0 1\n#OBJECTIVE 1\n1 0 -1\n",
       "test.dat:13: #OBJECTIVE 1: expected 1 rows (#nCtr) of 4 numbers (2 coefficients, lower, "
       "upper) = 4, got 3"},
      {kHeader2 + "#OBJECTIVE 0\n1 1 0 1\n", "missing #OBJECTIVE 1 (#nObj = 2)"},
      {kHeader2 + body + "#OBJECTIVE 2\n1 1 0 1\n",
       "test.dat:15: expected a level number below #nObj = 2"},
      {kHeader2 + body + "#OBJECTIVE 1\n1 1 0 1\n", "test.dat:15: duplicate #OBJECTIVE 1"},
      {kHeader2 + "#OBJECTIVE 0\n1 abc 0 1\n#OBJECTIVE 1\n1 0 -1 1\n",
       "test.dat:12: expected a number, got 'abc'"},
      {kHeader2 + "#OBJECTIVE 0\n1 nan 0 1\n#OBJECTIVE 1\n1 0 -1 1\n",
       "test.dat:12: expected a number, got 'nan'"},
      {kHeader2 + "#OBJECTIVE 0\n1 1 1e13 1e14\n#OBJECTIVE 1\n1 0 -1 1\n",
       "test.dat:12: lower bound '1e13' means +infinity"},
      {kHeader2 + "#OBJECTIVE 0\n1 1 -1e13 -1e12\n#OBJECTIVE 1\n1 0 -1 1\n",
       "test.dat:12: upper bound '-1e12' means -infinity"},
      {kHeader2 + body + "#Solution\n1\n", "#Solution: expected 2 numbers (#nVar), got 1"},
      {kHeader2 + body + "#Foo\n1\n", "test.dat:15: unknown section #Foo"},
      {kHeader2 + body + "# poise-damping 1\n",
       "test.dat:15: poise-damping: expected 2 numbers (one per level), got 1"},
      {kHeader2 + body + "# poise-damping 1 -1\n", "damping: expected a finite number >= 0"},
      {kHeader2 + "#OBJECTIVE\n1 1 0 1\n#OBJECTIVE 1\n1 0 -1 1\n",
       "test.dat:11: #OBJECTIVE: expected the level number on the same line"},
      {"#HierType\n200\n#nVar\n2\n#nObj\n1\n#nCtr\n1\n#ObjType\n100\n#OBJECTIVE 0\n3 0 1\n",
       "test.dat:12: expected a 1-based variable index (an integer in 1..2), got '3'"},
      {"#HierType\n210\n#nVar\n2\n#nObj\n1\n#nCtr\n1\n#ObjType\n200\n#OBJECTIVE 0\n1 1 0 1 7\n",
       "test.dat:12: expected an active state (0 inactive, 1 lower, 2 upper, 3 equality)"},
      {"#HierType\n100\n#nVar\n2\n#nObj\n1\n#nCtr\n1\n#ObjType\n200\n#OBJECTIVE 0\n1 1 1e12\n",
       "test.dat:12: equality right-hand side '1e12' means infinity"},
      {"#HierType\n200\n#nVar\n1\n#nObj\n1\n#nCtr\n1\n#ObjType\n200\n#OBJECTIVE 0\n1 2 1\n",
       "test.dat: "},  // lower > upper: Problem::validate's own message, prefixed
  };
  for (const BrokenInput& c : cases) {
    EXPECT_TRUE(throws_with([&] { parse(c.text); }, c.expected)) << "input:\n" << c.text;
  }
}

// Truncating a valid file anywhere, or flipping bytes into garbage, gives a clean
// std::invalid_argument (or, rarely, another valid file), never a crash.
TEST(HlsIoLexls, TruncatedAndGarbledFilesAreRejectedCleanly) {
  std::mt19937 rng(3);
  testing::RandomShape shape;
  shape.lexls_compatible = true;
  const std::string text = to_text(random_file(rng, shape));
  for (std::size_t length = 0; length < text.size(); ++length) {
    try {
      parse(text.substr(0, length));
    } catch (const std::invalid_argument&) {
    }
  }
  std::uniform_int_distribution<std::size_t> position(0, text.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int trial = 0; trial < 300; ++trial) {
    std::string garbled = text;
    for (int flips = 0; flips < 3; ++flips)
      garbled[position(rng)] = static_cast<char>(byte(rng));
    try {
      parse(garbled);
    } catch (const std::invalid_argument&) {
    }
  }
}

TEST(HlsIoLexls, WriterRejectsWhatTheFormatCannotHold) {
  ProblemFile empty;
  empty.problem.num_variables = 1;
  std::ostringstream out;
  EXPECT_TRUE(throws_with([&] { write_lexls(out, empty); }, "at least one level"));

  ProblemFile huge;
  huge.problem.num_variables = 1;
  huge.problem.levels.resize(1);
  huge.problem.levels[0].resize(1, 1);
  huge.problem.levels[0].lower[0] = 5e12;  // finite, but reads back as infinity
  huge.problem.levels[0].upper[0] = kInfinity;
  EXPECT_TRUE(throws_with([&] { write_lexls(out, huge); }, "level 0, row 0"));
}

}  // namespace
}  // namespace poise::hls::io
