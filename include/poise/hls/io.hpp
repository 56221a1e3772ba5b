// Hierarchy problem files: a JSON format of our own and the LexLS text format (docs/hls-files.md).
//
// Both readers are strict about sizes and counts and throw std::invalid_argument whose message
// starts with the source name and names the JSON field path (`levels[1].A[0]: ...`) or the text
// line (`file.dat:12: ...`) together with what was expected. After parsing, Problem::validate()
// runs, so a returned ProblemFile always holds a well-formed problem.
#pragma once

#include <Eigen/Core>

#include <iosfwd>
#include <optional>
#include <string>

#include "poise/hls/problem.hpp"

namespace poise::hls::io {

// Magnitudes at or beyond this stand for infinity in the LexLS text format (reading); infinities
// are written as +-kLexlsInfinity.
inline constexpr double kLexlsInfinity = 1e12;

// A problem together with the optional extras a file may carry.
struct ProblemFile {
  Problem problem;
  std::optional<Eigen::VectorXd> solution_guess;  // a starting x
  std::optional<ActiveSet> active_set;            // a starting active set, shaped like problem
  std::optional<Eigen::VectorXd> solution;        // a reference solution, e.g. from another solver
  std::string description;  // free text; JSON "description", LexLS writes it as comment lines
};

enum class Format { kJson, kLexls };

const char* to_string(Format format);
// "json" or "lexls"; throws std::invalid_argument otherwise.
Format parse_format(const std::string& name);
// By suffix: ".json" -> kJson, ".dat" -> kLexls; throws std::invalid_argument otherwise.
Format format_from_path(const std::string& path);

// `source` names the input in error messages (usually the file path).
ProblemFile read_json(std::istream& in, const std::string& source);
ProblemFile read_lexls(std::istream& in, const std::string& source);

// JSON: one document, pretty-printed one row per line. Throws std::invalid_argument for an
// infinity the format cannot express (a lower side of +inf or an upper side of -inf).
void write_json(std::ostream& out, const ProblemFile& file);
// LexLS: #HierType 210 when an active set is present, 100 when every row is an equality,
// otherwise 200. A level-0 with only simple bounds becomes an #ObjType 100 objective; simple
// bounds anywhere else are written as general unit rows (same meaning, LexLS has no other way).
// Non-zero damping is kept in a `# poise-damping` comment that read_lexls understands.
void write_lexls(std::ostream& out, const ProblemFile& file);

// Files; `format` defaults to format_from_path(path). Throws std::runtime_error if the file
// cannot be opened.
ProblemFile read_problem_file(const std::string& path, std::optional<Format> format = {});
void write_problem_file(const std::string& path, const ProblemFile& file,
                        std::optional<Format> format = {});

// ||v_k|| per level for a given x: each row's distance from A_k x (or x_j) to [l, u]. This is the
// smallest slack that x admits, so it matches Solution::level_violation at the solver's x.
Eigen::VectorXd level_violations(const Problem& problem, const Eigen::VectorXd& x);

// True if `active` has one state per general row and per bound row of every level.
bool active_set_fits(const Problem& problem, const ActiveSet& active);

}  // namespace poise::hls::io
