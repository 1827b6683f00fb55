#include <catch2/catch.hpp>

#include "lxguard/base/span.h"
#include "lxguard/base/static_vector.h"

using namespace lxg;

TEST_CASE("span: views, subspan clamps, at() checks bounds") {
  int a[5] = {1, 2, 3, 4, 5};
  Span<int> s(a);
  CHECK(s.size() == 5);
  CHECK(s[4] == 5);
  CHECK(s.at(5) == nullptr);
  REQUIRE(s.at(0) != nullptr);
  CHECK(*s.at(0) == 1);
  CHECK(s.subspan(3).size() == 2);
  CHECK(s.subspan(3, 100).size() == 2);
  CHECK(s.subspan(9).empty());
  CHECK(s.first(2).size() == 2);
  Span<const int> c = s;  // mutable converts to const
  int sum = 0;
  for (int v : c) sum += v;
  CHECK(sum == 15);
}

TEST_CASE("static_vector: full policy rejects, counts and keeps contents") {
  StaticVector<int, 3> v;
  CHECK(v.empty());
  CHECK(v.push_back(1).is_ok());
  CHECK(v.push_back(2).is_ok());
  CHECK(v.push_back(3).is_ok());
  CHECK(v.full());
  Status s = v.push_back(4);
  CHECK(s.code() == StatusCode::kResourceExhausted);
  CHECK(v.push_back(5).code() == StatusCode::kResourceExhausted);
  CHECK(v.dropped() == 2);
  CHECK(v.size() == 3);
  CHECK(v[2] == 3);
  v.erase(0);
  CHECK(v.size() == 2);
  CHECK(v[0] == 2);
  CHECK(v[1] == 3);
  v.erase(7);  // out of range: no-op
  CHECK(v.size() == 2);
  v.pop_back();
  CHECK(v.back() == 2);
  v.clear();
  CHECK(v.empty());
  CHECK(v.dropped() == 0);
  v.pop_back();  // no-op on empty
  CHECK(v.size() == 0);
}

TEST_CASE("static_vector: span view covers the live elements only") {
  StaticVector<int, 8> v;
  for (int i = 0; i < 5; ++i) CHECK(v.push_back(i * i).is_ok());
  auto s = v.span();
  CHECK(s.size() == 5);
  CHECK(s[4] == 16);
}
