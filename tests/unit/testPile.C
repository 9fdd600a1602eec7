// A dense resting bed (impulse model) neither sinks nor jitters: after
// settling, its height stays put, its kinetic energy is that of rest, and
// overlaps stay a small fraction of the fibre diameter

#include "TestHelpers.H"
#include <random>

using namespace testing_chain;

TEST(Pile, DenseBedRestsWithoutSinkingOrJitter)
{
  // with either impulse solver (SystemParameters::solver)
  for (const std::string solver : {"pgs", "nncg"})
  {
    SCOPED_TRACE(solver);
    SystemParameters p = params2D();
    p.solver = solver;
    p.contact.restitution = 0.4;
    p.contact.friction = 0.5;
    p.maxStep = 1e-4;
    p.maxIterations = 30;
    ChainSystem sys(p);
    const double W = 0.06;
    sys.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
    sys.addWall(Wall::plane(Vec3(-W/2, 0, 0), Vec3::UnitX()));
    sys.addWall(Wall::plane(Vec3(W/2, 0, 0), -Vec3::UnitX()));

    const SegmentProperties s = rod(0.004, 8e-4);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> U(-1, 1);
    int n = 0;
    for (int row = 0; row < 12; ++row)
    {
        for (int col = 0; col < 4; ++col, ++n)
        {
            Chain c = Chain::uniform(Dimension::two, 3, s);
            const Vec3 start(-W/2 + 0.002 + col*0.0145, 0.003 + row*0.004, 0);
            c.setAxes(start, {Vec3(1, 0.1*U(rng), 0), Vec3(1, 0.1*U(rng), 0), Vec3(1, 0.1*U(rng), 0)});
            c.setAllJoints({1e-6, 1e-9});
            sys.addChain(c);
        }
    }
    auto meanHeight = [&]()
    {
        double y = 0;
        int k = 0;
        for (const Chain& c : sys.chains())
            for (int i = 0; i < c.nSegments(); ++i) { y += c.centre(i).y(); ++k; }
        return y/k;
    };
    sys.advance(0.4);
    const double y1 = meanHeight();
    double worstOverlap = 0, worstKE = 0;
    for (int k = 0; k < 5; ++k)
    {
        sys.advance(0.04);
        worstOverlap = std::max(worstOverlap, sys.statistics().maxOverlap);
        worstKE = std::max(worstKE, sys.kineticEnergy());
    }
    const double y2 = meanHeight();
    double mass = 0;
    for (const Chain& c : sys.chains()) mass += c.mass();
    EXPECT_TRUE(allFinite(sys));
    EXPECT_LT(std::abs(y2 - y1), 0.01*s.diameter) << "the bed sinks or rises";
    EXPECT_LT(worstOverlap, 0.05*s.diameter);
    // jitter: kinetic energy per unit mass far below g d (a fall of one
    // diameter), i.e. speeds well under a mm/s
    EXPECT_LT(worstKE/mass, 1e-6*9.81*s.diameter);
    for (const Chain& c : sys.chains()) EXPECT_GT(c.centre(0).y(), 0.0);
  }
}


// The contacts per segment that the fibre-weighted decomposition weighs:
// a rod on the floor under another rod counts the floor's contacts and the
// pair's, the rod on top the pair's alone, a rod in the air none
TEST(Pile, ContactCountsPerSegment)
{
    SystemParameters p = params2D();
    p.contact.restitution = 0;
    p.maxStep = 1e-4;
    ChainSystem sys(p);
    sys.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
    const SegmentProperties s = rod(0.01, 1e-3);
    const double r = 0.5*s.diameter;
    for (const double y : {r, 3*r, 0.05})
    {
        Chain c = Chain::uniform(Dimension::two, 2, s);
        c.setStraight(Vec3(0, y, 0), Vec3::UnitX());
        c.setAllJoints({1e-6, 1e-9});
        sys.addChain(c);
    }
    sys.advance(2e-4);
    const std::vector<std::vector<int>> n = sys.contactCounts();
    ASSERT_EQ(n.size(), 3u);
    int bottom = 0, top = 0, air = 0;
    for (int i = 0; i < 2; ++i)
    {
        EXPECT_GE(n[0][i], 2) << "segment " << i << " of the bottom rod: floor and rod above";
        EXPECT_GE(n[1][i], 1) << "segment " << i << " of the top rod";
        bottom += n[0][i]; top += n[1][i]; air += n[2][i];
    }
    EXPECT_EQ(air, 0);
    // every contact is the bottom rod's (floor or pair); the pairs are the
    // top rod's too
    EXPECT_EQ(bottom, sys.statistics().nContacts);
    EXPECT_LT(top, bottom);
}


// Restitution is for impacts, contacts that close anew, not for enduring
// contacts: a contact that carried load at the end of the last step and
// still approaches faster than the restitution threshold at the end of
// this one is load passed on through a pile, or what the iterative solve
// left there, and is stopped without rebound. Restituting such contacts
// kept a 1000-fibre pile of 63 layers jittering for ever (tests/benchmarks:
// 132 impacts per step at 20 sweeps). Here a rod rests on the floor; it is
// then lifted by half the resting envelope and driven into the floor at
// 5 cm/s: its contacts are enduring, and it stops. The same rod set down
// afresh (no contact memory) at that height and speed bounces at e times
// its approach speed (Poisson)
TEST(Pile, EnduringContactsAreNotRestituted)
{
    const double e = 0.4, v = 0.05, h = 1e-4;
    const SegmentProperties s = rod(5e-3, 3.4e-4);
    const double lift = 0.5e-3*s.diameter;         // half the resting envelope
    auto drive = [&](bool enduring)
    {
        SystemParameters p = params2D();
        p.contact.restitution = e;
        p.contact.friction = 0.5;
        p.maxStep = h;
        ChainSystem sys(p);
        sys.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
        Chain c = Chain::uniform(Dimension::two, 3, s);
        c.setStraight(Vec3(0, s.radius(), 0), Vec3::UnitX());
        c.setAllJoints({2e-6, 1e-9});
        sys.addChain(c);
        if (enduring) sys.advance(0.01);            // resting: contacts carry its weight
        Chain& C = sys.chains()[0];
        const double y = C.segmentStart(0).y();
        C.setStraight(Vec3(0, y + lift, 0), Vec3::UnitX());
        C.setRigidVelocity(Vec3(0, -v, 0), Vec3::Zero());
        sys.step(h);
        return sys.chains()[0].pointVelocity(1, sys.chains()[0].centre(1)).y();
    };
    EXPECT_NEAR(drive(true), 0.0, 9.81*h) << "an enduring contact bounced";
    EXPECT_NEAR(drive(false), e*v, 0.05*e*v) << "an impact did not restitute";
}


// The solver's convergence as the statistics report it: a stack of rods
// on the floor holds the weight above each contact, which projected
// Gauss-Seidel from rest passes down one contact a sweep at best. Its first
// solve cannot reach the tolerance in one sweep: the bottom contact alone
// must take 8 rods' weight, the first sweep's change at least g h (the
// weight of one rod in a step, as a speed), so every solve of the stack in
// that step stops at maxIterations = 1, reported with a last change of at
// least the tolerance. Given sweeps enough, the settled stack converges
// within the tolerance: no solve stops at maxIterations
TEST(Pile, SolvesStoppedAtMaxIterationsAreReported)
{
    const double h = 1e-4;
    auto stack = [&](int maxIt, double overlap = 0)
    {
        SystemParameters p = params2D();
        p.contact.restitution = 0;
        p.contact.friction = 0.5;
        p.maxStep = h;
        p.maxIterations = maxIt;
        p.tolerance = 1e-6;
        auto sys = std::make_unique<ChainSystem>(p);
        sys->addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
        const SegmentProperties s = rod(0.01, 1e-3);
        for (int k = 0; k < 8; ++k)
        {
            Chain c = Chain::uniform(Dimension::two, 1, s);
            c.setStraight(Vec3(-0.005, (2*k + 1)*s.radius() - k*overlap, 0), Vec3::UnitX());
            sys->addChain(c);
        }
        return sys;
    };
    {
        auto sys = stack(1);
        sys->step(h);
        const StepStatistics& st = sys->statistics();
        EXPECT_GT(st.solves, 0);
        EXPECT_EQ(st.cappedSolves, st.solves) << "a one-sweep solve of the stack converged";
        EXPECT_GE(st.maxLastChange, 9.81*h);
        EXPECT_EQ(st.recoverySolves, 0) << "rods that just touch have no overlap to remove";
    }
    {
        // each rod sunk a tenth of a diameter into the one below: the
        // split impulse pushes each of the 7 pairs apart (at recoverySpeed
        // at most), the top rod at 7 times that relative to the bottom
        // one, which one sweep cannot reach
        auto sys = stack(1, 1e-4);
        sys->step(h);
        const StepStatistics& st = sys->statistics();
        EXPECT_GT(st.recoverySolves, 0);
        EXPECT_EQ(st.cappedRecoverySolves, st.recoverySolves);
        EXPECT_GE(st.maxRecoveryChange, 1e-6);
    }
    {
        auto sys = stack(500);
        sys->advance(0.05);
        sys->step(h);
        const StepStatistics& st = sys->statistics();
        EXPECT_GT(st.solves, 0);
        EXPECT_EQ(st.cappedSolves, 0) << "largest last change " << st.maxLastChange;
        EXPECT_EQ(st.maxLastChange, 0.0);
        EXPECT_EQ(st.cappedRecoverySolves, 0);
    }
}
