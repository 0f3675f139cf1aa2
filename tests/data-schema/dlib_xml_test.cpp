#include <gtest/gtest.h>

#include "avateer/data_schema/dlib_xml.h"
#include "testing.h"

namespace avateer::schema {
namespace {

constexpr const char* kTwoFaces = R"(<?xml version='1.0' encoding='ISO-8859-1'?>
<dataset><name>t</name><comment>c &amp; d</comment><images>
  <image file='a.jpg' width='100' height='80'>
    <box top='10' left='20' width='30' height='31'>
      <part name='00' x='21' y='11'/><part name='01' x='40' y='12'/>
    </box>
    <box top='1' left='2' width='3' height='4' ignore='1'><label>face</label></box>
  </image>
  <image file='b.png'/>
</images></dataset>)";

TEST(DlibXml, ReadsSeveralFacesPerImage) {
  auto d = parse_dlib_xml(kTwoFaces, "two.xml");
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->name, "t");
  EXPECT_EQ(d->comment, "c & d");
  ASSERT_EQ(d->images.size(), 2u);
  EXPECT_EQ(d->face_count(), 2u);
  const DlibImage& a = d->images[0];
  EXPECT_EQ(a.width, 100);
  EXPECT_EQ(a.height, 80);
  ASSERT_EQ(a.boxes[0].parts.size(), 2u);
  EXPECT_EQ(a.boxes[0].parts[1].xy, Eigen::Vector2d(40, 12));  // 0-based, unchanged
  EXPECT_TRUE(a.boxes[1].ignore);
  EXPECT_EQ(a.boxes[1].label, "face");
  EXPECT_FALSE(d->images[1].width.has_value());
  auto pts = parts_as_points(a.boxes[0], 2);
  ASSERT_TRUE(pts);
  EXPECT_EQ((*pts)(0, 0), 21);
  EXPECT_FALSE(parts_as_points(a.boxes[0], 3));  // part 2 missing
}

TEST(DlibXml, RoundTripKeepsFractionalCoordinatesWhenAsked) {
  DlibDataset d;
  d.name = "n <&> 'q'";
  DlibImage im;
  im.file = "x y.jpg";
  DlibBox b;
  b.top = 1;
  b.left = 2;
  b.width = 3;
  b.height = 4;
  Eigen::MatrixX2d p(68, 2);
  for (int i = 0; i < 68; ++i) p.row(i) << i * 0.1, i * 0.3 + 0.05;
  b.parts = points_as_parts(p);
  im.boxes = {b, b};
  d.images = {im};
  auto text = format_dlib_xml(d, {.integer_coordinates = false});
  ASSERT_TRUE(text);
  auto back = parse_dlib_xml(*text, "mem");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, d);
  // dlib's own convention: integers.
  auto rounded = parse_dlib_xml(format_dlib_xml(d).value(), "mem");
  ASSERT_TRUE(rounded);
  EXPECT_EQ(rounded->images[0].boxes[0].parts[67].xy, Eigen::Vector2d(7, 20));
}

struct Bad {
  const char* name;
  const char* text;
  const char* field;
};

class DlibMalformed : public ::testing::TestWithParam<Bad> {};

TEST_P(DlibMalformed, GivesAnErrorNamingTheFileAndField) {
  auto d = parse_dlib_xml(GetParam().text, "bad.xml");
  ASSERT_FALSE(d) << GetParam().name;
  EXPECT_NE(d.error().message().find("bad.xml"), std::string::npos) << d.error().message();
  EXPECT_NE(d.error().message().find(GetParam().field), std::string::npos) << d.error().message();
}

INSTANTIATE_TEST_SUITE_P(
    All, DlibMalformed,
    ::testing::Values(
        Bad{"truncated", "<dataset><images><image file='a.jpg'><box top='1'", "line 1"}, Bad{"not_xml", "hello", "No document element"},
        Bad{"wrong_root", "<images/>", "dataset"}, Bad{"no_images", "<dataset></dataset>", "dataset.images"},
        Bad{"no_file", "<dataset><images><image/></images></dataset>", "images[0].file"},
        Bad{"box_missing_top", "<dataset><images><image file='a'><box left='1' width='1' height='1'/></image></images></dataset>",
            "images[0].box[0].top"},
        Bad{"nan_part",
            "<dataset><images><image file='a'><box top='0' left='1' width='1' height='1'><part name='00' x='nan' "
            "y='1'/></box></image></images></dataset>",
            "part[0].x"},
        Bad{"duplicate_part",
            "<dataset><images><image file='a'><box top='0' left='1' width='1' height='1'><part name='00' x='1' y='1'/><part name='00' x='1' "
            "y='1'/></box></image></images></dataset>",
            "part[1].name"},
        Bad{"negative_size", "<dataset><images><image file='a'><box top='0' left='1' width='-1' height='1'/></image></images></dataset>", "box[0]"},
        Bad{"bad_width", "<dataset><images><image file='a' width='wide'/></images></dataset>", "images[0].width"},
        Bad{"huge_value", "<dataset><images><image file='a'><box top='1e300' left='1' width='1' height='1'/></image></images></dataset>", "top"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace avateer::schema
