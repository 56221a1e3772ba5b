// Shared helpers of the hls_io tests: exact comparisons and random problems.
#pragma once

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "poise/hls/io.hpp"

namespace poise::hls::io::testing {

// Exact equality, infinities included (inf == inf holds for doubles).
inline bool same_vector(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && (a.array() == b.array()).all();
}

inline ::testing::AssertionResult same_problem(const Problem& a, const Problem& b) {
  if (a.num_variables != b.num_variables)
    return ::testing::AssertionFailure() << "num_variables";
  if (a.num_levels() != b.num_levels())
    return ::testing::AssertionFailure() << "num_levels";
  for (int k = 0; k < a.num_levels(); ++k) {
    const Level& x = a.levels[k];
    const Level& y = b.levels[k];
    const auto fail = [k](const char* what) {
      return ::testing::AssertionFailure() << "level " << k << ": " << what << " differs";
    };
    if (x.rows() != y.rows() || (x.rows() > 0 && x.A != y.A))
      return fail("A");
    if (!same_vector(x.lower, y.lower))
      return fail("lower");
    if (!same_vector(x.upper, y.upper))
      return fail("upper");
    if (x.bounds.index.size() != y.bounds.index.size() || x.bounds.index != y.bounds.index) {
      return fail("bounds.index");
    }
    if (!same_vector(x.bounds.lower, y.bounds.lower))
      return fail("bounds.lower");
    if (!same_vector(x.bounds.upper, y.bounds.upper))
      return fail("bounds.upper");
    if (x.damping != y.damping)
      return fail("damping");
  }
  return ::testing::AssertionSuccess();
}

inline ::testing::AssertionResult same_file(const ProblemFile& a, const ProblemFile& b) {
  auto result = same_problem(a.problem, b.problem);
  if (!result)
    return result;
  const auto same_optional = [](const std::optional<Eigen::VectorXd>& x,
                                const std::optional<Eigen::VectorXd>& y) {
    return x.has_value() == y.has_value() && (!x || same_vector(*x, *y));
  };
  if (!same_optional(a.solution_guess, b.solution_guess)) {
    return ::testing::AssertionFailure() << "solution_guess differs";
  }
  if (!same_optional(a.solution, b.solution)) {
    return ::testing::AssertionFailure() << "solution differs";
  }
  if (a.active_set.has_value() != b.active_set.has_value()) {
    return ::testing::AssertionFailure() << "active_set presence differs";
  }
  if (a.active_set) {
    for (std::size_t k = 0; k < a.active_set->size(); ++k) {
      if ((*a.active_set)[k].general != (*b.active_set)[k].general ||
          (*a.active_set)[k].bounds != (*b.active_set)[k].bounds) {
        return ::testing::AssertionFailure() << "active_set level " << k << " differs";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

struct RandomShape {
  bool lexls_compatible = false;  // bounds only as a bounds-only level 0
  bool with_active_set = true;
  bool with_vectors = true;
};

// A random well-formed problem file with every kind of row: equalities, one- and two-sided
// inequalities, inert rows, values of awkward magnitude (1e-300, 1/3, 1e11) and damping.
inline ProblemFile random_file(std::mt19937& rng, const RandomShape& shape) {
  std::uniform_real_distribution<double> uniform(-2.0, 2.0);
  std::uniform_int_distribution<int> pick(0, 5);
  const auto awkward = [&]() {
    switch (pick(rng)) {
      case 0:
        return 1e-300;
      case 1:
        return 1.0 / 3.0;
      case 2:
        return -1e11;  // large but below the LexLS infinity threshold
      default:
        return uniform(rng);
    }
  };
  const auto sides = [&](double& lower, double& upper) {
    const double a = awkward();
    switch (pick(rng)) {
      case 0:
        lower = upper = a;
        break;
      case 1:
        lower = -kInfinity, upper = a;
        break;
      case 2:
        lower = a, upper = kInfinity;
        break;
      case 3:
        lower = -kInfinity, upper = kInfinity;
        break;
      default:
        lower = a, upper = a + 1.5;
    }
  };
  ProblemFile file;
  Problem& p = file.problem;
  p.num_variables = std::uniform_int_distribution<int>(1, 6)(rng);
  const int levels = std::uniform_int_distribution<int>(1, 4)(rng);
  p.levels.resize(static_cast<std::size_t>(levels));
  for (int k = 0; k < levels; ++k) {
    Level& level = p.levels[static_cast<std::size_t>(k)];
    int general = std::uniform_int_distribution<int>(0, 4)(rng);
    int bounds = std::uniform_int_distribution<int>(0, 3)(rng);
    if (shape.lexls_compatible) {
      if (k == 0 && bounds > 0)
        general = 0;
      if (k > 0)
        bounds = 0;
    }
    level.resize(general, p.num_variables, bounds);
    for (int i = 0; i < general; ++i) {
      for (int j = 0; j < p.num_variables; ++j)
        level.A(i, j) = awkward();
      sides(level.lower[i], level.upper[i]);
    }
    for (int i = 0; i < bounds; ++i) {
      level.bounds.index[i] = std::uniform_int_distribution<int>(0, p.num_variables - 1)(rng);
      sides(level.bounds.lower[i], level.bounds.upper[i]);
    }
    level.damping = pick(rng) == 0 ? 1e-3 : 0.0;
  }
  if (shape.with_active_set) {
    ActiveSet active(static_cast<std::size_t>(levels));
    std::uniform_int_distribution<int> state(0, 3);
    for (int k = 0; k < levels; ++k) {
      for (int i = 0; i < p.levels[static_cast<std::size_t>(k)].rows(); ++i) {
        active[static_cast<std::size_t>(k)].general.push_back(static_cast<ActiveState>(state(rng)));
      }
      for (int i = 0; i < p.levels[static_cast<std::size_t>(k)].bounds.size(); ++i) {
        active[static_cast<std::size_t>(k)].bounds.push_back(static_cast<ActiveState>(state(rng)));
      }
    }
    file.active_set = active;
  }
  if (shape.with_vectors) {
    file.solution_guess = Eigen::VectorXd::Random(p.num_variables) / 3.0;
    file.solution = Eigen::VectorXd::Random(p.num_variables) * 1e5;
  }
  return file;
}

// Checks that `action` throws std::invalid_argument whose message contains `expected`.
template <typename Action>
::testing::AssertionResult throws_with(Action action, const std::string& expected) {
  try {
    action();
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    if (message.find(expected) != std::string::npos)
      return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "message \"" << message << "\" does not contain \"" << expected << "\"";
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "wrong exception type: " << e.what();
  }
  return ::testing::AssertionFailure() << "no exception (expected \"" << expected << "\")";
}

}  // namespace poise::hls::io::testing
