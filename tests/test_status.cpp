#include <catch2/catch.hpp>

#include <cstring>

#include "lxguard/base/status.h"

using namespace lxg;

namespace {
Status fails_with(const char* reason) { return Status(StatusCode::kMalformed, reason); }
Status chain(bool fail) {
  LXG_TRY(fail ? fails_with("inner: broken") : Status::ok());
  return Status(StatusCode::kNotFound, "reached the end");
}
Result<int> half(int v) {
  if (v % 2 != 0) return Status(StatusCode::kInvalidArgument, "half: odd value");
  return v / 2;
}
Result<int> quarter(int v) {
  int h = 0;
  LXG_ASSIGN_OR_RETURN(h, half(v));
  return half(h);
}
}  // namespace

TEST_CASE("status: default is ok and has a reason string") {
  Status s;
  CHECK(s.is_ok());
  CHECK(static_cast<bool>(s));
  CHECK(std::strcmp(s.reason(), "ok") == 0);
  CHECK(s.code() == StatusCode::kOk);
}

TEST_CASE("status: error keeps its code and reason") {
  Status s = fails_with("ipv4: bad header checksum");
  CHECK_FALSE(s.is_ok());
  CHECK(s.code() == StatusCode::kMalformed);
  CHECK(std::strcmp(s.reason(), "ipv4: bad header checksum") == 0);
  CHECK(std::strcmp(status_code_name(s.code()), "malformed") == 0);
}

TEST_CASE("status: LXG_TRY propagates the first failure") {
  CHECK(std::strcmp(chain(true).reason(), "inner: broken") == 0);
  CHECK(std::strcmp(chain(false).reason(), "reached the end") == 0);
}

TEST_CASE("result: value or reason, and LXG_ASSIGN_OR_RETURN") {
  auto a = quarter(8);
  REQUIRE(a.is_ok());
  CHECK(*a == 2);
  auto b = quarter(6);  // 6 -> 3 -> odd
  REQUIRE_FALSE(b.is_ok());
  CHECK(std::strcmp(b.status().reason(), "half: odd value") == 0);
  CHECK(b.value_or(-1) == -1);
  auto c = quarter(5);
  CHECK(c.status().code() == StatusCode::kInvalidArgument);
}

TEST_CASE("result: built from an ok status is an internal error, not a silent value") {
  Result<int> r(Status::ok());
  CHECK_FALSE(r.is_ok());
  CHECK(r.status().code() == StatusCode::kInternal);
}
