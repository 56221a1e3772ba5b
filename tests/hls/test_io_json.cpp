// JSON problem files: the documented example, round trips, and a list of broken inputs.
#include <gtest/gtest.h>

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
  return read_json(in, "test.json");
}

std::string to_text(const ProblemFile& file) {
  std::ostringstream out;
  write_json(out, file);
  return out.str();
}

// The example of docs/hls-files.md, built by hand.
TEST(HlsIoJson, ReadsTheDocumentedExample) {
  const ProblemFile file = parse(R"({"variables": 3,
     "levels": [
       {"A": [[1, 0, 2], [0, 1, 0]], "lower": [0, null], "upper": [null, 1],
        "bounds": {"index": [0, 2], "lower": [-1, 0], "upper": [1, 0]}},
       {"A": [[1, 1, 1]], "lower": [2], "upper": [2]}
     ]})");
  Problem expected;
  expected.num_variables = 3;
  expected.levels.resize(2);
  expected.levels[0].resize(2, 3, 2);
  expected.levels[0].A << 1, 0, 2, 0, 1, 0;
  expected.levels[0].lower << 0, -kInfinity;
  expected.levels[0].upper << kInfinity, 1;
  expected.levels[0].bounds.index << 0, 2;
  expected.levels[0].bounds.lower << -1, 0;
  expected.levels[0].bounds.upper << 1, 0;
  expected.levels[1].resize(1, 3);
  expected.levels[1].A << 1, 1, 1;
  expected.levels[1].lower << 2;
  expected.levels[1].upper << 2;
  EXPECT_TRUE(same_problem(file.problem, expected));
  EXPECT_FALSE(file.active_set.has_value());
  EXPECT_FALSE(file.solution.has_value());
  EXPECT_FALSE(file.solution_guess.has_value());
}

TEST(HlsIoJson, ReadsOptionalFields) {
  const ProblemFile file = parse(R"({"description": "d", "variables": 2,
     "levels": [{"bounds": {"index": [1], "lower": [null], "upper": [3]}},
                {"A": [[1, 1]], "lower": [1], "upper": [1], "damping": 0.25}],
     "active_set": [{"bounds": ["upper"]}, {"general": ["equality"]}],
     "solution_guess": [0.5, 0.5], "solution": [1, 0]})");
  EXPECT_EQ(file.description, "d");
  EXPECT_EQ(file.problem.levels[0].rows(), 0);
  EXPECT_EQ(file.problem.levels[0].bounds.size(), 1);
  EXPECT_EQ(file.problem.levels[0].bounds.lower[0], -kInfinity);
  EXPECT_EQ(file.problem.levels[1].damping, 0.25);
  ASSERT_TRUE(file.active_set.has_value());
  EXPECT_EQ((*file.active_set)[0].bounds.at(0), ActiveState::kUpper);
  EXPECT_TRUE((*file.active_set)[0].general.empty());
  EXPECT_EQ((*file.active_set)[1].general.at(0), ActiveState::kEquality);
  EXPECT_EQ(file.solution_guess->size(), 2);
  EXPECT_EQ((*file.solution)[0], 1.0);
}

// Write -> read gives back exactly the same numbers (shortest round-trip formatting), for many
// random problems with infinities, equalities, damping, active sets and guesses.
TEST(HlsIoJson, RoundTripIsExact) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    testing::RandomShape shape;
    shape.with_active_set = trial % 3 != 0;
    shape.with_vectors = trial % 2 == 0;
    ProblemFile original = random_file(rng, shape);
    if (trial % 5 == 0)
      original.description = "trial \"" + std::to_string(trial) + "\"\nline 2";
    const std::string text = to_text(original);
    const ProblemFile back = parse(text);
    ASSERT_TRUE(same_file(original, back)) << text;
    EXPECT_EQ(back.description, original.description);
    EXPECT_EQ(to_text(back), text);  // the writer is deterministic
  }
}

TEST(HlsIoJson, WriterRejectsUnrepresentableInfinity) {
  ProblemFile file;
  file.problem.num_variables = 1;
  file.problem.levels.resize(1);
  file.problem.levels[0].resize(1, 1);
  file.problem.levels[0].lower[0] = kInfinity;  // a lower side of +inf has no JSON spelling
  file.problem.levels[0].upper[0] = kInfinity;
  std::ostringstream out;
  EXPECT_TRUE(throws_with([&] { write_json(out, file); }, "write_json: "));
}

struct BrokenInput {
  const char* text;
  const char* expected;  // part of the error message
};

// Every broken input is rejected with the source name and the field path in the message.
TEST(HlsIoJson, RejectsBrokenInputs) {
  const BrokenInput cases[] = {
      {"", "test.json: not valid JSON"},
      {R"({"variables": 3, "levels": [)", "test.json: not valid JSON"},
      {"[]", "(top level): expected an object"},
      {R"({"levels": []})", "test.json: variables: missing"},
      {R"({"variables": -1, "levels": []})", "variables: expected a non-negative integer"},
      {R"({"variables": 2.5, "levels": []})", "variables: expected a non-negative integer"},
      {R"({"variables": 2})", "levels: missing"},
      {R"({"variables": 2, "levels": {}})", "levels: expected an array"},
      {R"({"variables": 2, "levels": [3]})", "levels[0]: expected an object"},
      {R"({"variables": 2, "levels": [], "extra": 1})", "extra: unknown field"},
      {R"({"variables": 3, "levels": [{}, {"A": [[1, 1]], "lower": [0], "upper": [0]}]})",
       "levels[1].A[0]: expected 3 numbers, got 2"},
      {R"({"variables": 2, "levels": [{"A": [1, 1], "lower": [0], "upper": [0]}]})",
       "levels[0].A[0]: expected an array"},
      {R"({"variables": 2, "levels": [{"A": [[1, "x"]], "lower": [0], "upper": [0]}]})",
       "levels[0].A[0][1]: expected a number, got \"x\""},
      {R"({"variables": 2, "levels": [{"A": [[1, 1]], "upper": [0]}]})",
       "levels[0]: \"A\", \"lower\" and \"upper\" go together"},
      {R"({"variables": 2, "levels": [{"A": [[1, 1]], "lower": [0, 1], "upper": [0]}]})",
       "levels[0].lower: expected 1 entries (one per row of A), got 2"},
      {R"({"variables": 2, "levels": [{"A": [[1, 1]], "lower": [0], "upper": ["big"]}]})",
       "levels[0].upper[0]: expected a number or null"},
      {R"({"variables": 2, "levels": [{"bound": {}}]})", "levels[0].bound: unknown field"},
      {R"({"variables": 2, "levels": [{"bounds": {"index": [2], "lower": [0], "upper": [1]}}]})",
       "levels[0].bounds.index[0]: expected a variable index in 0..1, got 2"},
      {R"({"variables": 2, "levels": [{"bounds": {"index": [-1], "lower": [0], "upper": [1]}}]})",
       "levels[0].bounds.index[0]: expected a variable index"},
      {R"({"variables": 2, "levels": [{"bounds": {"index": [0], "lower": [0]}}]})",
       "levels[0].bounds.upper: missing"},
      {R"({"variables": 2, "levels": [{"bounds": {"index": [0, 1], "lower": [0], "upper": [1, 1]}}]})",
       "levels[0].bounds.lower: expected 2 entries (one per index), got 1"},
      {R"({"variables": 2, "levels": [{"damping": -1}]})",
       "levels[0].damping: expected a number >= 0"},
      {R"({"variables": 1, "levels": [{"A": [[1]], "lower": [2], "upper": [1]}]})",
       "test.json: "},  // lower > upper: Problem::validate's own message, prefixed
      {R"({"variables": 1, "levels": [{}], "active_set": []})",
       "active_set: expected 1 entries (one per level), got 0"},
      {R"({"variables": 1, "levels": [{"A": [[1]], "lower": [0], "upper": [1]}],
           "active_set": [{"general": ["low"]}]})",
       "active_set[0].general[0]: expected \"inactive\", \"lower\", \"upper\" or \"equality\""},
      {R"({"variables": 1, "levels": [{"A": [[1]], "lower": [0], "upper": [1]}],
           "active_set": [{}]})",
       "active_set[0].general: missing (the level has 1 rows)"},
      {R"({"variables": 3, "levels": [], "solution": [1, 2]})",
       "solution: expected 3 numbers, got 2"},
      {R"({"variables": 1, "levels": [], "solution_guess": [null]})",
       "solution_guess[0]: expected a number"},
      {R"({"variables": 1, "levels": [], "description": 5})", "description: expected a string"},
      // Found by fuzzing: the matrix was sized from "variables" before the rows were checked,
      // so a tiny file asked for terabytes (tests/fuzz/regressions/json/).
      {R"({"variables": 1000000000, "levels": [{"A": [[], [], [], [], [], [], [], [], [], []],
           "lower": [0, 0, 0, 0, 0, 0, 0, 0, 0, 0], "upper": [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]}]})",
       "levels[0].A[0]: expected 1000000000 numbers, got 0"},
  };
  for (const BrokenInput& c : cases) {
    EXPECT_TRUE(throws_with([&] { parse(c.text); }, c.expected)) << "input: " << c.text;
  }
}

// Truncating a valid file anywhere gives a clean std::invalid_argument, never a crash.
TEST(HlsIoJson, TruncatedFilesAreRejectedCleanly) {
  std::mt19937 rng(11);
  const std::string text = to_text(random_file(rng, {}));
  for (std::size_t length = 0; length + 2 < text.size(); ++length) {
    EXPECT_THROW(parse(text.substr(0, length)), std::invalid_argument) << "length " << length;
  }
}

}  // namespace
}  // namespace poise::hls::io
