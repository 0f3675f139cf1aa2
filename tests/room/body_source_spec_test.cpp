// open_body_source (avatar-runtime body_source.h): each kind opens its source; an option of
// another kind, a missing file or format is refused naming the field; real clips open (data).
#include <gtest/gtest.h>

#include "avateer/avatar_runtime/body_source.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

using Kind = BodySourceSpec::Kind;

TEST(BodySourceSpec, OptionsOfAnotherKindAreRefusedByName) {
  const struct {
    BodySourceSpec spec;
    const char* field;
  } cases[] = {
      {{.kind = Kind::kSynthetic, .units = "cm"}, "units"},
      {{.kind = Kind::kKinect, .path = "k.txt", .turn_degrees = 90, .kinect_format = "msrc12"}, "turn_degrees"},
      {{.kind = Kind::kBvh, .path = "a.bvh", .kinect_format = "msrc12"}, "kinect_format"},
      {{.kind = Kind::kBvh, .path = "a.bvh", .user = "bob"}, "user"},
      {{.kind = Kind::kKinect, .path = "k.txt"}, "kinect_format"},
      {{.kind = Kind::kBvh}, "path"},
      {{.kind = Kind::kSynthetic, .path = "walk.bvh"}, "path"},
      {{.kind = Kind::kOpenNi, .loop = true}, "loop"},
  };
  for (const auto& c : cases) {
    auto s = open_body_source(c.spec);
    ASSERT_FALSE(s) << to_string(c.spec.kind);
    EXPECT_EQ(s.error().source(), "body source spec");
    EXPECT_EQ(s.error().field(), c.field) << s.error().message();
  }
}

TEST(BodySourceSpec, EachKindOpensItsSource) {
  auto walk = open_body_source({.kind = Kind::kSynthetic});
  ASSERT_TRUE(walk) << walk.error().message();
  EXPECT_EQ((*walk)->fps(), 30);
  auto f = (*walk)->next();
  ASSERT_TRUE(f && *f);
  EXPECT_EQ((**f).capture_time_ns, 0);
  // A missing file is the factory's error, naming it.
  auto none = open_body_source({.kind = Kind::kBvh, .path = "/nonexistent/walk.bvh"});
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message().find("/nonexistent/walk.bvh"), std::string::npos);
  auto format = open_body_source({.kind = Kind::kKinect, .path = "k.txt", .kinect_format = "kinect2"});
  ASSERT_FALSE(format);
  EXPECT_NE(format.error().message().find("msrc12"), std::string::npos);
}

TEST(BodySourceSpec, RealClipsOpenWithTheirOptions) {
  AVATEER_REQUIRE_DATA(bvh, "body/bvh");
  std::optional<std::filesystem::path> clip;
  for (const auto& e : std::filesystem::recursive_directory_iterator(bvh)) {
    if (e.path().extension() == ".bvh") {
      clip = e.path();
      break;
    }
  }
  ASSERT_TRUE(clip);
  auto s = open_body_source({.kind = Kind::kBvh, .path = *clip, .loop = true, .turn_degrees = 180});
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_NE((*s)->description().find(clip->filename().string()), std::string::npos);
  auto f = (*s)->next();
  ASSERT_TRUE(f && *f);
}

}  // namespace
}  // namespace avateer::avatar
