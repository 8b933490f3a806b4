// The command-line framework of `ballast`: subcommands, argument parsing, one-line errors.
//
// Each subcommand lives in commands/<name>.cpp and exposes `int run_<name>(Args&)`; main.cpp lists
// them. Args parses "--key value", "--key=value", "--flag" and positionals; every value a command
// reads is checked, and any problem is a CliError whose message is printed as one line
// ("ballast convert: --max-faces: expected a positive integer, got 'abc'") with exit code 2.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace ballast::cli {

class CliError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  // `flags` are options without a value; every other option takes one.
  Args(std::vector<std::string> argv, std::set<std::string> flags);

  const std::vector<std::string>& positionals() const { return positionals_; }
  bool flag(const std::string& name);
  std::optional<std::string> value(const std::string& name);
  std::string value_or(const std::string& name, const std::string& fallback);
  std::string required(const std::string& name);
  double number(const std::string& name, double fallback);                 // finite
  long integer(const std::string& name, long fallback);
  // An integer option within [lo, hi]; else "--name: expected an integer from lo to hi, got '...'".
  long integer_in(const std::string& name, long fallback, long lo, long hi);
  // A seed: any integer from 0 to 2^64 - 1.
  std::uint64_t seed(const std::string& name, std::uint64_t fallback);
  // Every option given must have been read by the command; otherwise "unknown option --x".
  void finish() const;
  bool help_requested() const { return help_; }

 private:
  std::vector<std::string> positionals_;
  std::map<std::string, std::string> values_;
  std::set<std::string> given_flags_, read_;
  // "--key" last on the line, or followed by another option: "missing value" if the command reads
  // --key, "unknown option" if it does not (a typo is far likelier than a forgotten value).
  std::set<std::string> without_value_;
  bool help_ = false;
};

// Parses a finite double / an integer, naming `what` in the error (with the accepted range when the
// number is an integer too large for it).
double parse_number(const std::string& text, const std::string& what);
long parse_integer(const std::string& text, const std::string& what);
// A list of forces, each with its unit ("30kN,60kN", "500N", "1MN"), in N; `what` names the option.
std::vector<double> parse_forces(const std::string& text, const std::string& what);
long parse_integer_in(const std::string& text, const std::string& what, long lo, long hi);

struct Command {
  const char* name;
  const char* summary;
  const char* usage;  // full --help text
  int (*run)(Args&);
  std::set<std::string> flags;
};

}  // namespace ballast::cli
