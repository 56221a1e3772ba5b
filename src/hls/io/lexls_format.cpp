// The LexLS hierarchy text format: see docs/hls-files.md.
//
// Reading happens in two passes: the text is cut into sections (`#Name` header lines, each with
// the numbers that follow it, whatever the line splitting), then every section is interpreted
// with exact counts. Each token remembers its line so errors can point at it.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <istream>
#include <map>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "detail.hpp"

namespace poise::hls::io {

namespace {

constexpr int kHierEqualities = 100;
constexpr int kHierInequalities = 200;
constexpr int kHierWithActiveSet = 210;
constexpr int kObjSimpleBounds = 100;
constexpr int kObjGeneral = 200;
// Our extension: a comment LexLS itself ignores, holding one damping weight per level.
constexpr const char* kDampingComment = "poise-damping";

struct Token {
  std::string text;
  int line = 0;
};

struct Section {
  std::string name;           // without '#', e.g. "nVar", "OBJECTIVE"
  int line = 0;               // line of the header
  std::vector<Token> tokens;  // numbers on the header line first, then those after it
};

std::vector<Token> split_tokens(const std::string& text, int line) {
  std::vector<Token> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i])))
      ++i;
    const std::size_t start = i;
    while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i])))
      ++i;
    if (i > start)
      tokens.push_back({text.substr(start, i - start), line});
  }
  return tokens;
}

class LexlsReader {
 public:
  explicit LexlsReader(std::string source) : source_(std::move(source)) {}

  ProblemFile read(std::istream& in) {
    cut_sections(in);
    return interpret();
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw std::invalid_argument(source_ + (line > 0 ? ":" + std::to_string(line) : "") + ": " +
                                message);
  }

  void cut_sections(std::istream& in) {
    std::string text;
    int line = 0;
    bool in_section = false;
    while (std::getline(in, text)) {
      ++line;
      if (!text.empty() && text.back() == '\r')
        text.pop_back();
      std::vector<Token> tokens = split_tokens(text, line);
      if (tokens.empty())
        continue;
      const std::string& first = tokens.front().text;
      if (first[0] != '#') {
        if (!in_section)
          fail(line, "numbers before the first #Section header");
        sections_.back().tokens.insert(sections_.back().tokens.end(), tokens.begin(), tokens.end());
        continue;
      }
      const bool is_header = first.size() > 1 && std::isalpha(static_cast<unsigned char>(first[1]));
      if (!is_header) {
        // A comment; numbers after it still belong to the current section.
        if (first == "#" && tokens.size() > 1 && tokens[1].text == kDampingComment) {
          if (damping_line_ > 0)
            fail(line, std::string("duplicate ") + kDampingComment);
          damping_line_ = line;
          damping_tokens_.assign(tokens.begin() + 2, tokens.end());
        }
        continue;
      }
      std::string name = first.substr(1);
      tokens.erase(tokens.begin());
      // "#OBJECTIVE0" (no space) is how some writers spell "#OBJECTIVE 0".
      const std::string objective = "OBJECTIVE";
      if (name.size() > objective.size() && name.compare(0, objective.size(), objective) == 0) {
        tokens.insert(tokens.begin(), Token{name.substr(objective.size()), line});
        name = objective;
      }
      sections_.push_back(Section{name, line, std::move(tokens)});
      in_section = true;
    }
    if (in.bad())
      fail(0, "read error");
  }

  double parse_number(const Token& token) const {
    double value = 0.0;
    const char* begin = token.text.data();
    const char* end = begin + token.text.size();
    if (*begin == '+')
      ++begin;  // from_chars does not take a leading '+'
    const auto result = std::from_chars(begin, end, value);
    if (result.ec != std::errc() || result.ptr != end || std::isnan(value)) {
      fail(token.line, "expected a number, got '" + token.text + "'");
    }
    return value;
  }

  int parse_integer(const Token& token, int min, int max, const std::string& what) const {
    const double value = parse_number(token);
    if (value != std::floor(value) || value < min || value > max) {
      fail(token.line, "expected " + what + " (an integer in " + std::to_string(min) + ".." +
                           std::to_string(max) + "), got '" + token.text + "'");
    }
    return static_cast<int>(value);
  }

  const Section* find(const std::string& name) const {
    const Section* found = nullptr;
    for (const Section& s : sections_) {
      if (s.name != name)
        continue;
      if (found != nullptr) {
        fail(s.line, "duplicate #" + name + " (first at line " + std::to_string(found->line) + ")");
      }
      found = &s;
    }
    return found;
  }

  const Section& require(const std::string& name) const {
    const Section* s = find(name);
    if (s == nullptr)
      fail(0, "missing section #" + name);
    return *s;
  }

  void expect_count(const Section& s, std::size_t expected, const std::string& what) const {
    if (s.tokens.size() != expected) {
      fail(s.line, "#" + s.name + ": expected " + what + ", got " +
                       std::to_string(s.tokens.size()) + " numbers");
    }
  }

  int read_single(const std::string& name, int min, int max, const std::string& what) const {
    const Section& s = require(name);
    expect_count(s, 1, "1 number (" + what + ")");
    return parse_integer(s.tokens[0], min, max, what);
  }

  // Lower side: magnitudes >= kLexlsInfinity mean -infinity; +"infinity" can never be met.
  double lower_side(const Token& token) const {
    const double value = parse_number(token);
    if (value <= -kLexlsInfinity)
      return -kInfinity;
    if (value >= kLexlsInfinity) {
      fail(token.line, "lower bound '" + token.text + "' means +infinity (|value| >= 1e12)");
    }
    return value;
  }
  double upper_side(const Token& token) const {
    const double value = parse_number(token);
    if (value >= kLexlsInfinity)
      return kInfinity;
    if (value <= -kLexlsInfinity) {
      fail(token.line, "upper bound '" + token.text + "' means -infinity (|value| >= 1e12)");
    }
    return value;
  }
  double equality_side(const Token& token) const {
    const double value = parse_number(token);
    if (std::abs(value) >= kLexlsInfinity) {
      fail(token.line, "equality right-hand side '" + token.text +
                           "' means infinity (|value| >= 1e12); expected a finite value");
    }
    return value;
  }

  Eigen::VectorXd read_vector(const Section& s, int n) const {
    expect_count(s, static_cast<std::size_t>(n), std::to_string(n) + " numbers (#nVar)");
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i)
      v[i] = parse_number(s.tokens[static_cast<std::size_t>(i)]);
    return v;
  }

  ProblemFile interpret() const {
    static const char* const kKnown[] = {"HierType", "nVar",      "nObj",     "nCtr",
                                         "ObjType",  "OBJECTIVE", "SolGuess", "Solution"};
    for (const Section& s : sections_) {
      bool known = false;
      for (const char* k : kKnown)
        known = known || s.name == k;
      if (!known) {
        fail(s.line, "unknown section #" + s.name +
                         " (expected #HierType, #nVar, #nObj, #nCtr, #ObjType, #OBJECTIVE k, "
                         "#SolGuess or #Solution)");
      }
    }
    const int hier_type = read_single("HierType", 0, 1000, "the hierarchy type 100, 200 or 210");
    if (hier_type != kHierEqualities && hier_type != kHierInequalities &&
        hier_type != kHierWithActiveSet) {
      fail(require("HierType").line,
           "#HierType: expected 100, 200 or 210, got " + std::to_string(hier_type));
    }
    const int n = read_single("nVar", 1, 100'000'000, "the number of variables");
    const int num_objectives = read_single("nObj", 1, 1'000'000, "the number of levels");

    const Section& ctr = require("nCtr");
    expect_count(ctr, static_cast<std::size_t>(num_objectives),
                 std::to_string(num_objectives) + " row counts (one per level, #nObj)");
    const Section& obj_type = require("ObjType");
    expect_count(obj_type, static_cast<std::size_t>(num_objectives),
                 std::to_string(num_objectives) + " objective types (one per level, #nObj)");

    std::vector<const Section*> objectives(static_cast<std::size_t>(num_objectives), nullptr);
    for (const Section& s : sections_) {
      if (s.name != "OBJECTIVE")
        continue;
      // The level number must be on the header line, or a row's first number would be taken.
      if (s.tokens.empty() || s.tokens[0].line != s.line) {
        fail(s.line, "#OBJECTIVE: expected the level number on the same line (#OBJECTIVE k)");
      }
      const int k = parse_integer(s.tokens[0], 0, num_objectives - 1,
                                  "a level number below #nObj = " + std::to_string(num_objectives));
      if (objectives[static_cast<std::size_t>(k)] != nullptr) {
        fail(s.line, "duplicate #OBJECTIVE " + std::to_string(k));
      }
      objectives[static_cast<std::size_t>(k)] = &s;
    }

    ProblemFile file;
    file.problem.num_variables = n;
    file.problem.levels.resize(static_cast<std::size_t>(num_objectives));
    if (hier_type == kHierWithActiveSet)
      file.active_set.emplace(num_objectives);
    for (int k = 0; k < num_objectives; ++k) {
      const Section* s = objectives[static_cast<std::size_t>(k)];
      if (s == nullptr) {
        fail(0, "missing #OBJECTIVE " + std::to_string(k) +
                    " (#nObj = " + std::to_string(num_objectives) + ")");
      }
      const int rows =
          parse_integer(ctr.tokens[static_cast<std::size_t>(k)], 0, 100'000'000, "a row count");
      const int type = parse_integer(obj_type.tokens[static_cast<std::size_t>(k)], 0, 1000,
                                     "an objective type 100 or 200");
      if (type != kObjSimpleBounds && type != kObjGeneral) {
        fail(obj_type.line, "#ObjType: level " + std::to_string(k) + ": expected 100 or 200, got " +
                                std::to_string(type));
      }
      if (type == kObjSimpleBounds && k != 0) {
        fail(obj_type.line, "#ObjType: level " + std::to_string(k) +
                                ": simple bounds (100) are only allowed as the first level");
      }
      read_objective(*s, k, rows, type == kObjSimpleBounds, hier_type, file);
    }
    if (const Section* s = find("SolGuess"))
      file.solution_guess = read_vector(*s, n);
    if (const Section* s = find("Solution"))
      file.solution = read_vector(*s, n);
    if (damping_line_ > 0) {
      if (damping_tokens_.size() != static_cast<std::size_t>(num_objectives)) {
        fail(damping_line_, std::string(kDampingComment) + ": expected " +
                                std::to_string(num_objectives) + " numbers (one per level), got " +
                                std::to_string(damping_tokens_.size()));
      }
      for (int k = 0; k < num_objectives; ++k) {
        const Token& t = damping_tokens_[static_cast<std::size_t>(k)];
        const double d = parse_number(t);
        if (!(d >= 0.0) || std::isinf(d))
          fail(t.line, "damping: expected a finite number >= 0");
        file.problem.levels[static_cast<std::size_t>(k)].damping = d;
      }
    }
    return file;
  }

  void read_objective(const Section& s, int k, int rows, bool simple, int hier_type,
                      ProblemFile& file) const {
    const int leading = simple ? 1 : file.problem.num_variables;  // index, or coefficients
    const int sides = hier_type == kHierEqualities ? 1 : 2;
    const int state = hier_type == kHierWithActiveSet ? 1 : 0;
    const int columns = leading + sides + state;
    const std::size_t expected = static_cast<std::size_t>(rows) * columns;
    const std::size_t got = s.tokens.size() - 1;  // minus the level number
    if (got != expected) {
      const std::string layout =
          simple ? "index, " + std::string(sides == 1 ? "value" : "lower, upper")
                 : std::to_string(leading) + " coefficients, " +
                       (sides == 1 ? "value" : "lower, upper");
      fail(s.line, "#OBJECTIVE " + std::to_string(k) + ": expected " + std::to_string(rows) +
                       " rows (#nCtr) of " + std::to_string(columns) + " numbers (" + layout +
                       (state ? ", active state" : "") + ") = " + std::to_string(expected) +
                       ", got " + std::to_string(got));
    }
    Level& level = file.problem.levels[static_cast<std::size_t>(k)];
    const int n = file.problem.num_variables;
    level.resize(simple ? 0 : rows, n, simple ? rows : 0);
    std::vector<ActiveState> states(static_cast<std::size_t>(state ? rows : 0));
    for (int i = 0; i < rows; ++i) {
      const Token* row = &s.tokens[1 + static_cast<std::size_t>(i) * columns];
      double lower = 0.0;
      double upper = 0.0;
      if (sides == 1) {
        lower = upper = equality_side(row[leading]);
      } else {
        lower = lower_side(row[leading]);
        upper = upper_side(row[leading + 1]);
      }
      if (simple) {
        level.bounds.index[i] = parse_integer(row[0], 1, n, "a 1-based variable index") - 1;
        level.bounds.lower[i] = lower;
        level.bounds.upper[i] = upper;
      } else {
        for (int j = 0; j < n; ++j)
          level.A(i, j) = parse_number(row[j]);
        level.lower[i] = lower;
        level.upper[i] = upper;
      }
      if (state) {
        states[static_cast<std::size_t>(i)] = static_cast<ActiveState>(parse_integer(
            row[columns - 1], 0, 3, "an active state (0 inactive, 1 lower, 2 upper, 3 equality)"));
      }
    }
    if (state) {
      LevelActiveSet& active = (*file.active_set)[static_cast<std::size_t>(k)];
      (simple ? active.bounds : active.general) = std::move(states);
    }
  }

  std::string source_;
  std::vector<Section> sections_;
  int damping_line_ = 0;
  std::vector<Token> damping_tokens_;
};

std::string side_text(double value) {
  if (value == kInfinity)
    return "1e12";
  if (value == -kInfinity)
    return "-1e12";
  return detail::format_number(value);
}

bool is_equality(double lower, double upper) {
  return lower == upper && std::isfinite(lower);
}

bool all_equalities(const Problem& problem) {
  for (const Level& level : problem.levels) {
    for (int i = 0; i < level.rows(); ++i) {
      if (!is_equality(level.lower[i], level.upper[i]))
        return false;
    }
    for (int i = 0; i < level.bounds.size(); ++i) {
      if (!is_equality(level.bounds.lower[i], level.bounds.upper[i]))
        return false;
    }
  }
  return true;
}

}  // namespace

ProblemFile read_lexls(std::istream& in, const std::string& source) {
  ProblemFile file = LexlsReader(source).read(in);
  detail::validate_file(file, source);
  return file;
}

void write_lexls(std::ostream& out, const ProblemFile& file) {
  detail::validate_file(file, "write_lexls");
  const Problem& problem = file.problem;
  if (problem.num_levels() == 0) {
    throw std::invalid_argument("write_lexls: the LexLS format needs at least one level");
  }
  const int n = problem.num_variables;
  const bool with_states = file.active_set.has_value();
  const int hier_type = with_states               ? kHierWithActiveSet
                        : all_equalities(problem) ? kHierEqualities
                                                  : kHierInequalities;
  // Level 0 with only simple bounds maps onto a simple-bounds objective; everywhere else bounds
  // become unit general rows after the level's own rows.
  const Level& first = problem.levels.front();
  const bool simple_first = first.rows() == 0 && first.bounds.size() > 0;

  out << "# Hierarchy written by poise (format: docs/hls-files.md); |value| >= 1e12 = infinity\n";
  if (!file.description.empty()) {
    std::size_t start = 0;
    while (start <= file.description.size()) {
      const std::size_t end = std::min(file.description.find('\n', start), file.description.size());
      out << "# " << file.description.substr(start, end - start) << "\n";
      start = end + 1;
    }
  }
  out << "#HierType\n" << hier_type << "\n#nVar\n" << n << "\n#nObj\n" << problem.num_levels();
  out << "\n#nCtr\n";
  for (int k = 0; k < problem.num_levels(); ++k) {
    const Level& level = problem.levels[k];
    out << (k ? " " : "") << level.rows() + level.bounds.size();
  }
  out << "\n#ObjType\n";
  for (int k = 0; k < problem.num_levels(); ++k) {
    out << (k ? " " : "") << (k == 0 && simple_first ? kObjSimpleBounds : kObjGeneral);
  }
  out << "\n";
  bool any_damping = false;
  for (const Level& level : problem.levels)
    any_damping = any_damping || level.damping != 0.0;
  if (any_damping) {
    out << "# " << kDampingComment;
    for (const Level& level : problem.levels)
      out << " " << detail::format_number(level.damping);
    out << "\n";
  }

  const auto write_sides = [&](double lower, double upper, int k, int row) {
    const bool representable = hier_type == kHierEqualities
                                   ? std::abs(lower) < kLexlsInfinity
                                   : lower < kLexlsInfinity && upper > -kLexlsInfinity;
    if (!representable) {
      throw std::invalid_argument("write_lexls: level " + std::to_string(k) + ", row " +
                                  std::to_string(row) + ": side beyond +-1e12 on the wrong side " +
                                  "cannot be written (|value| >= 1e12 reads back as infinity)");
    }
    if (hier_type == kHierEqualities) {
      out << " " << detail::format_number(lower);
    } else {
      out << " " << side_text(lower) << " " << side_text(upper);
    }
  };
  const auto write_state = [&](ActiveState state) {
    if (with_states)
      out << " " << static_cast<int>(state);
  };

  for (int k = 0; k < problem.num_levels(); ++k) {
    const Level& level = problem.levels[k];
    const LevelActiveSet* states = with_states ? &(*file.active_set)[k] : nullptr;
    out << "#OBJECTIVE " << k << "\n";
    if (k == 0 && simple_first) {
      for (int i = 0; i < level.bounds.size(); ++i) {
        out << level.bounds.index[i] + 1;
        write_sides(level.bounds.lower[i], level.bounds.upper[i], k, i);
        if (states)
          write_state(states->bounds[static_cast<std::size_t>(i)]);
        out << "\n";
      }
      continue;
    }
    for (int i = 0; i < level.rows(); ++i) {
      for (int j = 0; j < n; ++j)
        out << (j ? " " : "") << detail::format_number(level.A(i, j));
      write_sides(level.lower[i], level.upper[i], k, i);
      if (states)
        write_state(states->general[static_cast<std::size_t>(i)]);
      out << "\n";
    }
    for (int i = 0; i < level.bounds.size(); ++i) {
      for (int j = 0; j < n; ++j)
        out << (j ? " " : "") << (j == level.bounds.index[i] ? 1 : 0);
      write_sides(level.bounds.lower[i], level.bounds.upper[i], k, level.rows() + i);
      if (states)
        write_state(states->bounds[static_cast<std::size_t>(i)]);
      out << "\n";
    }
  }
  const auto write_vector = [&](const char* name, const Eigen::VectorXd& v) {
    out << "#" << name << "\n";
    for (int i = 0; i < v.size(); ++i)
      out << (i ? " " : "") << detail::format_number(v[i]);
    out << "\n";
  };
  if (file.solution_guess)
    write_vector("SolGuess", *file.solution_guess);
  if (file.solution)
    write_vector("Solution", *file.solution);
}

}  // namespace poise::hls::io
