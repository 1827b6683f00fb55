// Command-line options for the lxguard subcommands (host only).
//
// Every subcommand declares its options up front; parse() refuses unknown options, missing
// values and repeated options with a one-line reason naming the option, and getters convert
// values with range checks that also name the option ("--t: expected an integer in 0..255").
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace lxg::tools {

struct OptionSpec {
  const char* name;      // without the leading "--"
  const char* value;     // placeholder for the value ("F", "PORT"), or nullptr for a flag
  const char* help;
};

class Args {
 public:
  // argv[0] is the subcommand's name; the rest are its options.
  static std::optional<Args> parse(int argc, char** argv, const std::vector<OptionSpec>& specs,
                                   std::string* error);

  bool has(const std::string& name) const { return values_.count(name) != 0; }
  std::string get(const std::string& name, const std::string& fallback = "") const;
  // Integer in [lo, hi]; on a bad value sets *error and returns nullopt.
  std::optional<std::int64_t> get_int(const std::string& name, std::int64_t fallback,
                                      std::int64_t lo, std::int64_t hi, std::string* error) const;
  std::optional<double> get_double(const std::string& name, double fallback, double lo, double hi,
                                   std::string* error) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
};

// "usage: lxguard NAME ...\n\n<summary>\n\noptions:\n  --x V   help" for --help.
std::string usage_text(const char* command, const char* synopsis, const char* summary,
                       const std::vector<OptionSpec>& specs);

// Parses or prints: returns nullopt and sets *exit_code (0 for --help, 2 for a bad option,
// after printing the reason to stderr) when the caller should return at once.
std::optional<Args> parse_or_exit(int argc, char** argv, const char* synopsis, const char* summary,
                                  std::vector<OptionSpec> specs, int* exit_code);

}  // namespace lxg::tools
