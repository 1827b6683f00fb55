#include "tools/lib/args.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace lxg::tools {

std::optional<Args> Args::parse(int argc, char** argv, const std::vector<OptionSpec>& specs,
                                std::string* error) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) != 0 || a.size() == 2) {
      args.positional_.push_back(a);
      continue;
    }
    std::string name = a.substr(2);
    std::optional<std::string> inline_value;
    if (auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const OptionSpec* spec = nullptr;
    for (const auto& s : specs)
      if (name == s.name) spec = &s;
    if (!spec) {
      *error = "unknown option '--" + name + "' (see --help)";
      return std::nullopt;
    }
    if (args.values_.count(name)) {
      *error = "option '--" + name + "' given twice";
      return std::nullopt;
    }
    if (!spec->value) {
      if (inline_value) {
        *error = "option '--" + name + "' takes no value";
        return std::nullopt;
      }
      args.values_[name] = "1";
      continue;
    }
    if (inline_value) {
      args.values_[name] = *inline_value;
    } else if (i + 1 < argc) {
      args.values_[name] = argv[++i];
    } else {
      *error = "option '--" + name + "' needs a value (" + spec->value + ")";
      return std::nullopt;
    }
  }
  return args;
}

std::string Args::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

std::optional<std::int64_t> Args::get_int(const std::string& name, std::int64_t fallback,
                                          std::int64_t lo, std::int64_t hi,
                                          std::string* error) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  const char* s = it->second.c_str();
  char* end = nullptr;
  errno = 0;
  long long v = std::strtoll(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) {
    *error = "--" + name + ": expected an integer in " + std::to_string(lo) + ".." +
             std::to_string(hi) + ", got '" + it->second + "'";
    return std::nullopt;
  }
  return v;
}

std::optional<double> Args::get_double(const std::string& name, double fallback, double lo,
                                       double hi, std::string* error) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  const char* s = it->second.c_str();
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(s, &end);
  if (errno != 0 || end == s || *end != '\0' || !(v >= lo && v <= hi)) {
    std::ostringstream o;
    o << "--" << name << ": expected a number in " << lo << ".." << hi << ", got '" << it->second
      << "'";
    *error = o.str();
    return std::nullopt;
  }
  return v;
}

std::string usage_text(const char* command, const char* synopsis, const char* summary,
                       const std::vector<OptionSpec>& specs) {
  std::ostringstream o;
  o << "usage: lxguard " << command << " " << synopsis << "\n\n" << summary << "\n";
  if (!specs.empty()) o << "\noptions:\n";
  for (const auto& s : specs) {
    std::string left = std::string("--") + s.name + (s.value ? std::string(" ") + s.value : "");
    o << "  " << left;
    for (std::size_t i = left.size(); i < 22; ++i) o << ' ';
    o << " " << s.help << "\n";
  }
  return o.str();
}

std::optional<Args> parse_or_exit(int argc, char** argv, const char* synopsis, const char* summary,
                                  std::vector<OptionSpec> specs, int* exit_code) {
  specs.push_back({"help", nullptr, "show this help"});
  std::string error;
  auto args = Args::parse(argc, argv, specs, &error);
  if (!args) {
    std::fprintf(stderr, "lxguard %s: %s\n", argv[0], error.c_str());
    *exit_code = 2;
    return std::nullopt;
  }
  if (args->has("help")) {
    std::fputs(usage_text(argv[0], synopsis, summary, specs).c_str(), stdout);
    *exit_code = 0;
    return std::nullopt;
  }
  return args;
}

}  // namespace lxg::tools
