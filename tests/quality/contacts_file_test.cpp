// The plain-text contacts file: format, errors with line numbers, round trip.

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "quality/contacts_file.h"

namespace dtgrasp::quality {
namespace {

ContactsFile Parse(const std::string& text) {
  std::istringstream in(text);
  return ParseContacts(in, "grasp.txt");
}

TEST(ContactsFileTest, ReadsTheDocumentedFormat) {
  const ContactsFile f = Parse(
      "# a grasp on a 7 cm sphere\n"
      "\n"
      "contact 0.035 0 0  -1 0 0   # before the centre is fine\n"
      "centre 0.001 -0.002 0.003\n"
      "\tmax_radius 0.035\n"
      "contact -0.035 0 0\t0.9995 0 0\r\n"
      "contact 0 0.035 0 0 -1 0\n");
  ASSERT_EQ(f.contacts.size(), 3u);
  EXPECT_EQ(f.p_OCm, Eigen::Vector3d(0.001, -0.002, 0.003));
  EXPECT_EQ(f.max_radius, 0.035);
  EXPECT_EQ(f.contacts[0].p_OC, Eigen::Vector3d(0.035, 0, 0));
  EXPECT_EQ(f.contacts[1].nhat_OC_in, Eigen::Vector3d(1, 0, 0));  // within the tolerance: renormalised
  EXPECT_EQ(f.contacts[2].nhat_OC_in, Eigen::Vector3d(0, -1, 0));
}

// The format takes unit normals: a normal of another length is a wrong file, not
// something to normalise silently; normals typed with a few digits are fine.
TEST(ContactsFileTest, NormalsMustBeUnitWithinTheTolerance) {
  const std::string head = "center 0 0 0\nmax_radius 1\n";
  DTGRASP_EXPECT_THROWS_MESSAGE(
      Parse(head + "contact 1 2 3 2 0 0\n"), ContactsFileError,
      "grasp.txt:3: contact normal (2, 0, 0) has length 2, not 1: the format takes unit "
      "normals (lengths within 0.001 of 1)");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse(head + "contact 1 2 3 0 0.5 0.5\n"), ContactsFileError,
                                "grasp.txt:3: contact normal (0, 0.5, 0.5) has length 0.707107, not 1");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse(head + "contact 1 2 3 0 0 1.0011\n"), ContactsFileError,
                                "has length 1.0011");
  const ContactsFile f = Parse(head + "contact 1 2 3 0.577 0.577 0.577\ncontact 1 2 3 0 0 -1.0009\n");
  ASSERT_EQ(f.contacts.size(), 2u);
  EXPECT_NEAR(f.contacts[0].nhat_OC_in.norm(), 1.0, 1e-15);
  EXPECT_NEAR(f.contacts[0].nhat_OC_in.x(), 1.0 / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(f.contacts[1].nhat_OC_in.z(), -1.0, 1e-15);
}

TEST(ContactsFileTest, ZeroContactsIsLegal) {
  const ContactsFile f = Parse("center 0 0 0\nmax_radius +1e-1\n");
  EXPECT_TRUE(f.contacts.empty());
  EXPECT_EQ(f.max_radius, 0.1);
}

TEST(ContactsFileTest, ErrorsNameTheLine) {
  const std::string head = "center 0 0 0\nmax_radius 1\n";
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse(head + "contact 1 2 3 4 5\n"), ContactsFileError,
                                "grasp.txt:3: contact needs 6 numbers, got 5");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse(head + "\n# x\ncontact 1 2 3 0 0 1 7\n"), ContactsFileError,
                                "grasp.txt:5: contact needs 6 numbers, got 7");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse(head + "contact 1 2 x 0 0 1\n"), ContactsFileError,
                                "grasp.txt:3: 'x' is not a number");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse(head + "contact 1 2 3.0.1 0 0 1\n"), ContactsFileError,
                                "grasp.txt:3: '3.0.1' is not a number");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse(head + "contact 1 2 3 0 0 nan\n"), ContactsFileError,
                                "grasp.txt:3: 'nan' is not finite");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse(head + "contact 1 2 3 0 0 0\n"), ContactsFileError,
                                "grasp.txt:3: contact normal is zero");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse(head + "point 1 2 3\n"), ContactsFileError,
                                "grasp.txt:3: unknown statement 'point'");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse("center 0 0 0\nmax_radius -2\n"), ContactsFileError,
                                "grasp.txt:2: max_radius must be > 0, got -2");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse("center 0 0\n"), ContactsFileError, "grasp.txt:1: center needs 3 numbers, got 2");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse(head + "centre 1 1 1\n"), ContactsFileError,
                                "grasp.txt:3: centre given twice (first on line 1)");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse(head + "max_radius 2\n"), ContactsFileError,
                                "grasp.txt:3: max_radius given twice (first on line 2)");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse("max_radius 1\n"), ContactsFileError, "grasp.txt: no 'center x y z' line");
  DTGRASP_EXPECT_THROWS_MESSAGE(Parse("center 0 0 0\n"), ContactsFileError, "grasp.txt: no 'max_radius r' line");
}

TEST(ContactsFileTest, RoundTripsThroughAFile) {
  ContactsFile f;
  f.p_OCm = Eigen::Vector3d(0.1, 1.0 / 3.0, -2e-7);
  f.max_radius = 0.0712345678901234;
  f.contacts.push_back({Eigen::Vector3d(1.0 / 7.0, 0.2, 0.3), Eigen::Vector3d(0.6, 0.0, -0.8)});
  f.contacts.push_back({Eigen::Vector3d(-0.1, 0.0, 0.0), Eigen::Vector3d(1.0, 0.0, 0.0)});
  dtgrasp::testing::TempDir dir;
  {
    std::ofstream out(dir / "grasp.txt");
    WriteContacts(out, f);
  }
  const ContactsFile g = ReadContactsFile(dir / "grasp.txt");
  EXPECT_EQ(g.p_OCm, f.p_OCm);
  EXPECT_EQ(g.max_radius, f.max_radius);
  ASSERT_EQ(g.contacts.size(), 2u);
  EXPECT_EQ(g.contacts[0].p_OC, f.contacts[0].p_OC);
  EXPECT_NEAR((g.contacts[0].nhat_OC_in - f.contacts[0].nhat_OC_in).norm(), 0.0, 1e-16);
  DTGRASP_EXPECT_THROWS_MESSAGE(ReadContactsFile(dir / "missing.txt"), ContactsFileError,
                                "cannot open the contacts file");
}

}  // namespace
}  // namespace dtgrasp::quality
