// Format selection, files on disk, level_violations and active_set_fits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "test_io_support.hpp"

namespace poise::hls::io {
namespace {

using testing::same_file;
using testing::throws_with;

TEST(HlsIoCommon, FormatFromSuffix) {
  EXPECT_EQ(format_from_path("a/b.json"), Format::kJson);
  EXPECT_EQ(format_from_path("b.dat"), Format::kLexls);
  EXPECT_TRUE(throws_with([] { format_from_path("b.txt"); }, "b.txt: cannot tell the format"));
  EXPECT_EQ(parse_format("lexls"), Format::kLexls);
  EXPECT_TRUE(throws_with([] { parse_format("xml"); }, "'xml' (expected json or lexls)"));
}

TEST(HlsIoCommon, FilesRoundTripInBothFormats) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("poise_hls_io_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::mt19937 rng(1);
  testing::RandomShape shape;
  shape.lexls_compatible = true;
  const ProblemFile original = testing::random_file(rng, shape);
  for (const char* name : {"p.json", "p.dat"}) {
    const std::string path = (dir / name).string();
    write_problem_file(path, original);
    EXPECT_TRUE(same_file(read_problem_file(path), original)) << name;
  }
  // An explicit format wins over the suffix.
  const std::string odd = (dir / "p.txt").string();
  write_problem_file(odd, original, Format::kLexls);
  EXPECT_TRUE(same_file(read_problem_file(odd, Format::kLexls), original));
  std::filesystem::remove_all(dir);
}

TEST(HlsIoCommon, MissingFileNamesThePath) {
  EXPECT_THROW(
      {
        try {
          read_problem_file("/nonexistent/x.json");
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("/nonexistent/x.json"), std::string::npos);
          throw;
        }
      },
      std::runtime_error);
}

// level_violations against the distances worked out by hand.
TEST(HlsIoCommon, LevelViolationsByHand) {
  Problem p;
  p.num_variables = 2;
  p.levels.resize(2);
  p.levels[0].resize(2, 2, 1);
  p.levels[0].A << 1, 1,  //
      1, -1;
  p.levels[0].lower << 0, -kInfinity;
  p.levels[0].upper << 1, 0.5;
  p.levels[0].bounds.index << 1;
  p.levels[0].bounds.lower << -kInfinity;
  p.levels[0].bounds.upper << -1;
  p.levels[1].resize(1, 2);
  p.levels[1].A << 0, 2;
  p.levels[1].lower << 3;
  p.levels[1].upper << 3;
  const Eigen::Vector2d x(2, 1);
  // level 0: x0 + x1 = 3 is 2 above 1; x0 - x1 = 1 is 0.5 above 0.5; x1 = 1 is 2 above -1.
  // level 1: 2 x1 = 2 is 1 below 3.
  const Eigen::VectorXd v = level_violations(p, x);
  EXPECT_DOUBLE_EQ(v[0], std::sqrt(4.0 + 0.25 + 4.0));
  EXPECT_DOUBLE_EQ(v[1], 1.0);
  EXPECT_TRUE(throws_with([&] { level_violations(p, Eigen::Vector3d::Zero()); }, "expected 2"));
}

TEST(HlsIoCommon, ActiveSetFits) {
  Problem p;
  p.num_variables = 2;
  p.levels.resize(1);
  p.levels[0].resize(1, 2, 2);
  ActiveSet active(1);
  active[0].general.resize(1);
  active[0].bounds.resize(2);
  EXPECT_TRUE(active_set_fits(p, active));
  active[0].bounds.resize(1);
  EXPECT_FALSE(active_set_fits(p, active));
  EXPECT_FALSE(active_set_fits(p, ActiveSet{}));
}

}  // namespace
}  // namespace poise::hls::io
