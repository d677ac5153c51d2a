// RAYS.csv parsing and HITS.csv formatting: exact round trips, clear errors.
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "TestSupport.h"
#include "geometry/Error.h"
#include "rays/RayGen.h"

using namespace grug;

namespace {
std::string writeFile(const std::string& dir, const std::string& name, const std::string& text)
{
    const std::string p = dir + "/" + name;
    std::ofstream(p) << text;
    return p;
}
void expectError(const std::string& path, const std::string& phrase)
{
    try {
        readRaysCsv(path);
        FAIL() << "expected an error containing '" << phrase << "'";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(phrase), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
}
} // namespace

TEST(RayFiles, ParsesValuesExactlyIncludingSpecials)
{
    const std::string dir = test::makeTempDir("rays");
    const auto p = writeFile(dir, "r.csv",
                             "ox,oy,oz,dx,dy,dz,tmin,tmax\n"
                             "0.1,-2.5,3e-3,0,-0,1,0,inf\r\n"
                             "\n"
                             "1e-40, 2 ,3,nan,1,1,0.5,1e30\n");
    const auto rays = readRaysCsv(p);
    ASSERT_EQ(rays.size(), 2u);
    EXPECT_EQ(rays[0].o.x, 0.1f);
    EXPECT_EQ(rays[0].o.z, 3e-3f);
    EXPECT_TRUE(std::signbit(rays[0].d.y));
    EXPECT_EQ(rays[0].tmax, std::numeric_limits<float>::infinity());
    EXPECT_EQ(rays[1].o.x, 1e-40f) << "denormals are kept";
    EXPECT_TRUE(std::isnan(rays[1].d.x));
    EXPECT_EQ(rays[1].tmin, 0.5f);
}

TEST(RayFiles, ErrorsNameFileAndLine)
{
    const std::string dir = test::makeTempDir("rays");
    expectError(dir + "/missing.csv", "cannot open");
    expectError(writeFile(dir, "empty.csv", ""), "empty ray file");
    expectError(writeFile(dir, "header.csv", "x,y,z\n"), ":1: header must be");
    expectError(writeFile(dir, "few.csv", "ox,oy,oz,dx,dy,dz,tmin,tmax\n1,2,3\n"), ":2: expected 8");
    expectError(writeFile(dir, "junk.csv", "ox,oy,oz,dx,dy,dz,tmin,tmax\n1,2,3,4,5,6,7,8x\n"), ":2: trailing");
    expectError(writeFile(dir, "word.csv", "ox,oy,oz,dx,dy,dz,tmin,tmax\n1,2,3,4,5,6,7,8\n1,two,3,4,5,6,7,8\n"),
                ":3: field 2 is not a number");
}

TEST(RayFiles, HitsCsvRoundTripsFloats)
{
    std::vector<Hit> hits(3);
    hits[0] = {5, 0.1f, 0, 0};
    hits[2] = {0, 1.0f / 3.0f, 0, 0};
    const std::string csv = hitsCsv(hits);
    EXPECT_EQ(csv.substr(0, 11), "ray,prim,t\n");
    EXPECT_NE(csv.find("1,-1,inf\n"), std::string::npos);
    const size_t pos = csv.find("2,0,");
    ASSERT_NE(pos, std::string::npos);
    EXPECT_EQ(std::strtof(csv.c_str() + pos + 4, nullptr), 1.0f / 3.0f) << "9 digits round-trip a float";
}

TEST(RayFiles, ReaderStreamsTheSameRaysAndCountMatches)
{
    const std::string dir = test::makeTempDir("rays");
    const std::string text = "ox,oy,oz,dx,dy,dz,tmin,tmax\r\n"
                             "0.1,-2.5,3e-3,0,-0,1,0,inf\r\n"
                             "\n"
                             "\r\n"
                             "1e-40, 2 ,3,nan,1,1,0.5,1e30\n"
                             "1,2,3,4,5,6,7,8"; // no final newline
    const auto p = writeFile(dir, "r.csv", text);
    const auto all = readRaysCsv(p);
    ASSERT_EQ(all.size(), 3u);
    RaysCsvReader reader(p);
    Ray r;
    for (const Ray& want : all) {
        ASSERT_TRUE(reader.next(r));
        EXPECT_EQ(r.o, want.o);
        EXPECT_EQ(std::isnan(r.d.x), std::isnan(want.d.x));
        EXPECT_EQ(r.tmax, want.tmax);
    }
    EXPECT_FALSE(reader.next(r));
    EXPECT_EQ(countRaysCsv(p), 3u) << "blank lines are not rays";
    EXPECT_EQ(countRaysCsv(writeFile(dir, "h.csv", "ox,oy,oz,dx,dy,dz,tmin,tmax\n")), 0u);
    EXPECT_EQ(countRaysCsv(writeFile(dir, "h2.csv", "ox,oy,oz,dx,dy,dz,tmin,tmax")), 0u) << "the header is no ray";
    EXPECT_THROW(countRaysCsv(dir + "/missing.csv"), InputError);
    // A bad line is found when the reader gets there, named by file:line.
    RaysCsvReader bad(writeFile(dir, "bad.csv", "ox,oy,oz,dx,dy,dz,tmin,tmax\n1,2,3,4,5,6,7,8\n\n1,2\n"));
    EXPECT_TRUE(bad.next(r));
    try {
        bad.next(r);
        FAIL() << "a short line must be an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("bad.csv:4: expected 8"), std::string::npos) << e.what();
    }
}

TEST(RayFiles, HitsCsvLineIsHitsCsvsLine)
{
    std::vector<Hit> hits(3);
    hits[0] = {5, 0.1f, 0, 0};
    hits[2] = {7, 1.0f / 3.0f, 0, 0};
    std::string lines = "ray,prim,t\n";
    char buf[64];
    for (size_t i = 0; i < hits.size(); ++i) lines.append(buf, size_t(hitsCsvLine(buf, i, hits[i])));
    EXPECT_EQ(lines, hitsCsv(hits));
    Hit far{2147483647, -3.40282347e+38f, 0, 0};
    EXPECT_EQ(std::string(buf, size_t(hitsCsvLine(buf, 18446744073709551615ull, far))),
              "18446744073709551615,2147483647,-3.40282347e+38\n")
        << "the longest line fits the buffer";
}
