// Contact geometry: closest points against hand-derived results, and finite
// results for parallel, collinear, crossing and zero-length (degenerate) pairs

#include "TestHelpers.H"
#include <random>

using namespace testing_chain;

TEST(Geometry, SkewSegmentsClosestPoints)
{
    // x-axis segment and a z-offset y-axis segment crossing above (0.3,0)
    const ClosestPoints cp = closestPoints
    (
        Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.3, -1, 0.5), Vec3(0.3, 1, 0.5)
    );
    EXPECT_NEAR(cp.s, 0.3, 1e-15);
    EXPECT_NEAR(cp.t, 0.5, 1e-15);
    EXPECT_NEAR(cp.distance, 0.5, 1e-15);
}

TEST(Geometry, EndpointRegions)
{
    const ClosestPoints cp = closestPoints
    (
        Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 1, 0), Vec3(3, 2, 0)
    );
    EXPECT_DOUBLE_EQ(cp.s, 1);
    EXPECT_DOUBLE_EQ(cp.t, 0);
    EXPECT_NEAR(cp.distance, std::sqrt(2.0), 1e-15);
}

TEST(Geometry, ParallelOverlapTakesMiddleAndTwoContacts)
{
    const ClosestPoints cp = closestPoints
    (
        Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 0.1, 0), Vec3(2, 0.1, 0)
    );
    EXPECT_NEAR(cp.distance, 0.1, 1e-15);
    EXPECT_NEAR(cp.p.x(), 0.75, 1e-12);     // middle of the overlap [0.5,1]

    GeometricContact c[2];
    const int n = segmentPairContacts
    (
        Vec3(0, 0, 0), Vec3(1, 0, 0), 0.04,
        Vec3(0.5, 0.1, 0), Vec3(2, 0.1, 0), 0.04, 0.1, Dimension::two, c
    );
    ASSERT_EQ(n, 2);
    EXPECT_NEAR(c[0].pA.x(), 0.5, 1e-12);
    EXPECT_NEAR(c[1].pA.x(), 1.0, 1e-12);
    for (int k = 0; k < 2; ++k)
    {
        EXPECT_NEAR(c[k].gap, 0.1 - 0.08, 1e-12);
        EXPECT_NEAR(c[k].normal.dot(Vec3(0, -1, 0)), 1.0, 1e-12);
    }
}

TEST(Geometry, DegenerateCasesAreFinite)
{
    GeometricContact c[2];
    const Vec3 z = Vec3::Zero();
    struct Case { Vec3 a0, a1, b0, b1; };
    const Case cases[] =
    {
        {z, Vec3(1, 0, 0), Vec3(0.2, 0, 0), Vec3(0.8, 0, 0)},      // collinear, overlapping
        {z, Vec3(1, 0, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)},          // identical
        {z, Vec3(1, 0, 0), Vec3(0.5, -0.5, 0), Vec3(0.5, 0.5, 0)}, // crossing: distance 0
        {z, z, Vec3(0, 0, 0), Vec3(1, 0, 0)},                      // zero-length A on B
        {z, z, z, z},                                              // two points
        {z, Vec3(1, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)},          // end to end
    };
    for (Dimension dim : {Dimension::two, Dimension::three})
    {
        for (const Case& k : cases)
        {
            const int n = segmentPairContacts(k.a0, k.a1, 0.05, k.b0, k.b1, 0.05, 0.01, dim, c);
            ASSERT_GE(n, 1);
            for (int j = 0; j < n; ++j)
            {
                EXPECT_TRUE(c[j].normal.allFinite());
                EXPECT_NEAR(c[j].normal.norm(), 1.0, 1e-12);
                EXPECT_TRUE(std::isfinite(c[j].gap));
                EXPECT_LE(c[j].gap, 0.0);
                if (dim == Dimension::two) EXPECT_EQ(c[j].normal.z(), 0.0);
            }
        }
    }
}

TEST(Geometry, RandomPairsAgreeWithSampling)
{
    // the closest distance is never above a dense sampling's minimum
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int trial = 0; trial < 200; ++trial)
    {
        Vec3 p1(U(rng), U(rng), U(rng)), q1(U(rng), U(rng), U(rng));
        Vec3 p2(U(rng), U(rng), U(rng)), q2(U(rng), U(rng), U(rng));
        if (trial % 4 == 0) q2 = p2 + (q1 - p1)*0.7;          // parallel
        const ClosestPoints cp = closestPoints(p1, q1, p2, q2);
        double best = 1e300;
        for (int i = 0; i <= 200; ++i)
            for (int j = 0; j <= 200; ++j)
                best = std::min(best, ((p1 + (q1 - p1)*(i/200.0)) - (p2 + (q2 - p2)*(j/200.0))).norm());
        EXPECT_LE(cp.distance, best + 1e-12);
        EXPECT_GE(cp.distance, best - 0.02);
        EXPECT_NEAR((cp.p - cp.q).norm(), cp.distance, 1e-14);
    }
}

TEST(Geometry, WallFaceContactsAndPolygonInterior)
{
    // 3D square face z = 0, normal +z; a segment lying flat just above it
    const Wall w = Wall::face
    (
        {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)}, Vec3::UnitZ()
    );
    GeometricContact c[2];
    int n = w.contacts(Vec3(0.2, 0.5, 0.06), Vec3(0.8, 0.5, 0.06), 0.05, 0.1, Dimension::three, true, c);
    ASSERT_EQ(n, 2);
    for (int k = 0; k < n; ++k)
    {
        EXPECT_NEAR(c[k].gap, 0.01, 1e-14);
        EXPECT_NEAR(c[k].normal.z(), 1.0, 1e-14);
    }
    // outside the face, near an edge: one contact on the edge
    n = w.contacts(Vec3(1.03, 0.5, 0.0), Vec3(1.5, 0.5, 0.0), 0.05, 0.1, Dimension::three, true, c);
    ASSERT_EQ(n, 1);
    EXPECT_NEAR(c[0].gap, 0.03 - 0.05, 1e-14);
    // a moving flight: velocity field of a rotation about the origin
    Wall f = Wall::face({Vec3(1, 0, 0), Vec3(2, 0, 0)}, Vec3::UnitY());
    f.setMotion(Vec3::Zero(), Vec3(0, 0, 2), Vec3::Zero(), true);
    EXPECT_NEAR(f.velocityAt(Vec3(1.5, 0, 0)).y(), 3.0, 1e-15);
    f.advance(pi/4);       // quarter turn
    EXPECT_NEAR(f.vertices()[1].y(), 2.0, 1e-12);
    EXPECT_NEAR(f.normal().x(), -1.0, 1e-12);
}


TEST(Geometry, TwoSidedFlightIsHitFromBothSides)
{
    // A flight (a free-standing plate, here the 2D line x in [0, 1], y = 0)
    // is hit from either side: the normal points to the segment and the gap
    // is its distance minus the radius. A one-sided boundary face instead
    // pushes a segment behind it back along its own normal.
    const double r = 0.05;
    for (const Dimension dim : {Dimension::two, Dimension::three})
    {
        Wall w = (dim == Dimension::two)
          ? Wall::face({Vec3(0, 0, 0), Vec3(1, 0, 0)}, Vec3::UnitY())
          : Wall::face({Vec3(0, 0, -1), Vec3(1, 0, -1), Vec3(1, 0, 1), Vec3(0, 0, 1)}, Vec3::UnitY());
        w.setTwoSided(true);
        for (const double side : {1.0, -1.0})
        {
            GeometricContact c[2];
            const int n = w.contacts
            (
                Vec3(0.3, side*0.08, 0), Vec3(0.6, side*0.08, 0), r, 0.1, dim, true, c
            );
            ASSERT_EQ(n, 2);
            for (int k = 0; k < n; ++k)
            {
                EXPECT_NEAR(c[k].gap, 0.08 - r, 1e-14);
                EXPECT_NEAR(c[k].normal.y(), side, 1e-14);
            }
        }
        w.setTwoSided(false);
        GeometricContact c[2];
        const int n = w.contacts
        (
            Vec3(0.3, -0.08, 0), Vec3(0.6, -0.08, 0), r, 0.1, dim, true, c
        );
        ASSERT_GE(n, 1);
        EXPECT_NEAR(c[0].normal.y(), 1.0, 1e-14);
        EXPECT_NEAR(c[0].gap, -0.08 - r, 1e-14);
    }
}

TEST(Geometry, WallContactsWithinAGapAreThoseOfALargerOneFoundWithinIt)
{
    // A search that reuses a wider search's contacts keeps those a search
    // within its own gap would find (Wall::foundWithin). Capsules of radius
    // 0.45 mm are thrown about the vertex of a drum-like corner (two
    // one-sided faces turning by 6 degrees), a plane and a two-sided
    // flight; the contacts within 0.2 mm must be those within 1 mm that
    // foundWithin keeps, point for point. Behind the line of a one-sided
    // face beyond its end, a capsule is found by its distance from the
    // face but given its depth along the normal: keeping a wider search's
    // contacts by their gap alone would keep such a contact the narrower
    // search does not find, which the test counts
    const double r = 4.5e-4, g1 = 2e-4, g2 = 1e-3;
    const double c6 = std::cos(0.1047), s6 = std::sin(0.1047);
    std::vector<Wall> walls;
    walls.push_back(Wall::face({Vec3(-0.01, 0, 0), Vec3(0, 0, 0)}, Vec3::UnitY()));
    walls.push_back(Wall::face({Vec3(0, 0, 0), Vec3(0.01*c6, 0.01*s6, 0)}, Vec3(-s6, c6, 0)));
    walls.push_back(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
    walls.push_back(Wall::face({Vec3(-0.01, 0, 0), Vec3(0, 0, 0)}, Vec3::UnitY()));
    walls.back().setTwoSided(true);

    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1, 1);
    int cases = 0, byGapAlone = 0;
    for (int trial = 0; trial < 20000; ++trial)
    {
        const Vec3 c(3e-3*U(rng), 2e-3*U(rng), 0);
        const double a = 3.2*U(rng);
        const Vec3 t(std::cos(a), std::sin(a), 0);
        const Vec3 a0 = c - 1e-3*t, a1 = c + 1e-3*t;
        for (const Wall& w : walls)
        {
            for (const bool start : {true, false})
            {
                GeometricContact n1[2], n2[2];
                const int k1 = w.contacts(a0, a1, r, g1, Dimension::two, start, n1);
                const int k2 = w.contacts(a0, a1, r, g2, Dimension::two, start, n2);
                int kept = 0, gapAlone = 0;
                for (int j = 0; j < k2; ++j)
                {
                    if (n2[j].gap <= g1) ++gapAlone;
                    if (!w.foundWithin(n2[j], r, g1, Dimension::two)) continue;
                    ASSERT_LT(kept, k1) << "trial " << trial << ": kept a contact the search within "
                        << g1 << " m does not find (gap " << n2[j].gap << ")";
                    EXPECT_EQ(n2[j].feature, n1[kept].feature);
                    EXPECT_EQ(n2[j].pA, n1[kept].pA);
                    EXPECT_EQ(n2[j].pB, n1[kept].pB);
                    EXPECT_EQ(n2[j].normal, n1[kept].normal);
                    EXPECT_EQ(n2[j].gap, n1[kept].gap);
                    ++kept;
                }
                EXPECT_EQ(kept, k1) << "trial " << trial;
                if (k1 > 0) ++cases;
                if (gapAlone != k1) ++byGapAlone;
            }
        }
    }
    EXPECT_GT(cases, 1000);
    // the cases a filter on the gap alone gets wrong are there
    EXPECT_GT(byGapAlone, 10);
}
