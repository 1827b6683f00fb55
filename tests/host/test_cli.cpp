// The CLI's outward contract: --help, --version, unknown commands and options.
#include <catch2/catch.hpp>

#include <string>

#include "lxguard/base/version.h"
#include "tests/host/cli_helpers.h"
#include "tools/lib/args.h"

namespace {
const std::string kLxguard = std::string(LXG_BUILD_DIR) + "/host/lxguard";
using lxg::test::Ran;
using lxg::test::run;
}  // namespace

TEST_CASE("cli: --version and --help") {
  auto v = run(kLxguard + " --version");
  CHECK(v.status == 0);
  CHECK(v.out == std::string("lxguard ") + lxg::kVersion + "\n");
  auto h = run(kLxguard + " --help");
  CHECK(h.status == 0);
  CHECK(h.out.find("decode") != std::string::npos);
  CHECK(h.out.find("listen") != std::string::npos);
}

TEST_CASE("cli: unknown command and no command fail with a reason") {
  auto u = run(kLxguard + " frobnicate");
  CHECK(u.status == 2);
  CHECK(u.out.find("unknown command 'frobnicate'") != std::string::npos);
  auto n = run(kLxguard + "");
  CHECK(n.status == 2);
}

TEST_CASE("args: options, values, errors naming the option") {
  using lxg::tools::Args;
  std::vector<lxg::tools::OptionSpec> specs = {{"pcap", "F", "input"}, {"summary", nullptr, "s"},
                                                {"t", "T", "threshold"}};
  std::string err;
  {
    const char* argv[] = {"decode", "--pcap", "a.pcap", "--summary", "--t=12"};
    auto a = Args::parse(5, const_cast<char**>(argv), specs, &err);
    REQUIRE(a);
    CHECK(a->get("pcap") == "a.pcap");
    CHECK(a->has("summary"));
    CHECK(*a->get_int("t", 9, 0, 255, &err) == 12);
    CHECK(*a->get_int("missing", 9, 0, 255, &err) == 9);
  }
  {
    const char* argv[] = {"decode", "--t", "300"};
    auto a = Args::parse(3, const_cast<char**>(argv), specs, &err);
    REQUIRE(a);
    CHECK_FALSE(a->get_int("t", 9, 0, 255, &err));
    CHECK(err.find("--t") != std::string::npos);
  }
  {
    const char* argv[] = {"decode", "--bogus"};
    CHECK_FALSE(Args::parse(2, const_cast<char**>(argv), specs, &err));
    CHECK(err.find("--bogus") != std::string::npos);
  }
  {
    const char* argv[] = {"decode", "--pcap"};
    CHECK_FALSE(Args::parse(2, const_cast<char**>(argv), specs, &err));
    CHECK(err.find("needs a value") != std::string::npos);
  }
  {
    const char* argv[] = {"decode", "--pcap", "a", "--pcap", "b"};
    CHECK_FALSE(Args::parse(5, const_cast<char**>(argv), specs, &err));
    CHECK(err.find("twice") != std::string::npos);
  }
}
