#include <gtest/gtest.h>

#include "avateer/data_schema/ibug_pts.h"
#include "testing.h"

namespace avateer::schema {
namespace {

constexpr const char* kThree = "version: 1\nn_points: 3\n{\n1 1\n10.5 20.25\n640 480\n}\n";

TEST(Pts, ReadsOneBasedAsZeroBased) {
  auto p = parse_pts(kThree, "three.pts");
  ASSERT_TRUE(p) << p.error().message();
  ASSERT_EQ(p->rows(), 3);
  // The centre of the top-left pixel is (1, 1) on disk and (0, 0) in memory.
  EXPECT_DOUBLE_EQ((*p)(0, 0), 0.0);
  EXPECT_DOUBLE_EQ((*p)(0, 1), 0.0);
  EXPECT_DOUBLE_EQ((*p)(1, 0), 9.5);
  EXPECT_DOUBLE_EQ((*p)(1, 1), 19.25);
  EXPECT_DOUBLE_EQ((*p)(2, 0), 639.0);
}

TEST(Pts, AcceptsCrlfAndVersionOnePointZero) {
  auto p = parse_pts("version: 1.0\r\nn_points:  2\r\n{\r\n3 4\r\n5 6\r\n}\r\n", "crlf.pts");
  ASSERT_TRUE(p) << p.error().message();
  EXPECT_EQ(p->rows(), 2);
  EXPECT_DOUBLE_EQ((*p)(1, 1), 5.0);
}

TEST(Pts, AnyPointCount) {
  Eigen::MatrixX2d big = Eigen::MatrixX2d::Random(812, 2) * 300.0;
  auto text = format_pts(big);
  ASSERT_TRUE(text);
  auto back = parse_pts(*text, "big.pts");
  ASSERT_TRUE(back) << back.error().message();
  ASSERT_EQ(back->rows(), 812);
  EXPECT_LT((*back - big).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Pts, RoundTripThroughAFile) {
  testing::ScratchDir dir;
  Eigen::MatrixX2d p(68, 2);
  for (int i = 0; i < 68; ++i) p.row(i) << 100.0 + i * 0.37, 200.0 - i * 1.13;
  ASSERT_TRUE(write_pts(dir / "a.pts", p));
  auto back = read_pts(dir / "a.pts");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_LT((*back - p).cwiseAbs().maxCoeff(), 1e-12);
}

struct Bad {
  const char* name;
  const char* text;
  ErrorKind kind;
  const char* field;  // expected in the message
};

class PtsMalformed : public ::testing::TestWithParam<Bad> {};

TEST_P(PtsMalformed, GivesAnErrorNamingTheFileAndField) {
  const Bad& b = GetParam();
  auto p = parse_pts(b.text, "bad.pts");
  ASSERT_FALSE(p) << b.name;
  EXPECT_EQ(p.error().kind(), b.kind) << p.error().message();
  EXPECT_NE(p.error().message().find("bad.pts"), std::string::npos) << p.error().message();
  EXPECT_NE(p.error().message().find(b.field), std::string::npos) << p.error().message();
}

INSTANTIATE_TEST_SUITE_P(All, PtsMalformed,
                         ::testing::Values(Bad{"empty", "", ErrorKind::kParse, "version"},
                                           Bad{"no header", "n_points: 1\n{\n1 1\n}\n", ErrorKind::kParse, "version"},
                                           Bad{"wrong version", "version: 2\nn_points: 1\n{\n1 1\n}\n", ErrorKind::kVersion, "version"},
                                           Bad{"truncated header", "version: 1\n", ErrorKind::kParse, "n_points"},
                                           Bad{"truncated points", "version: 1\nn_points: 3\n{\n1 1\n2 2\n", ErrorKind::kParse, "}"},
                                           Bad{"too few points", "version: 1\nn_points: 3\n{\n1 1\n2 2\n}\n", ErrorKind::kInvalid, "n_points"},
                                           Bad{"too many points", "version: 1\nn_points: 1\n{\n1 1\n2 2\n}\n", ErrorKind::kInvalid, "point 1"},
                                           Bad{"nan", "version: 1\nn_points: 2\n{\n1 1\nnan 2\n}\n", ErrorKind::kInvalid, "point 1.x"},
                                           Bad{"inf", "version: 1\nn_points: 1\n{\n1 inf\n}\n", ErrorKind::kInvalid, "point 0.y"},
                                           Bad{"not a number", "version: 1\nn_points: 1\n{\n1 abc\n}\n", ErrorKind::kInvalid, "point 0.y"},
                                           Bad{"missing y", "version: 1\nn_points: 1\n{\n1\n}\n", ErrorKind::kInvalid, "point 0.y"},
                                           Bad{"three numbers", "version: 1\nn_points: 1\n{\n1 2 3\n}\n", ErrorKind::kInvalid, "point 0.y"},
                                           Bad{"negative count", "version: 1\nn_points: -4\n{\n}\n", ErrorKind::kInvalid, "n_points"},
                                           Bad{"oversized count", "version: 1\nn_points: 99999999999\n{\n}\n", ErrorKind::kInvalid, "n_points"},
                                           Bad{"no brace", "version: 1\nn_points: 1\n1 1\n}\n", ErrorKind::kParse, "{"},
                                           Bad{"trailing junk", "version: 1\nn_points: 1\n{\n1 1\n}\nextra\n", ErrorKind::kParse, "after"}),
                         [](const auto& info) {
                           std::string n = info.param.name;
                           for (char& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return n;
                         });

TEST(Pts, WriterRefusesNaNAndEmpty) {
  Eigen::MatrixX2d p(2, 2);
  p << 1, 2, std::nan(""), 4;
  auto t = format_pts(p);
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message().find("point 1"), std::string::npos);
  EXPECT_FALSE(format_pts(Eigen::MatrixX2d(0, 2)));
}

TEST(Pts, MissingFileIsAnIoErrorNamingIt) {
  auto p = read_pts("/nonexistent/folder/x.pts");
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().kind(), ErrorKind::kIo);
  EXPECT_NE(p.error().message().find("/nonexistent/folder/x.pts"), std::string::npos);
}

}  // namespace
}  // namespace avateer::schema
