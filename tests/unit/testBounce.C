// VALIDATION.md case 2: a horizontal segment dropped on a floor with
// restitution e: apex heights e^(2n) h0, total time to rest
// sqrt(2 h0/g)(1+e)/(1-e) (less the tail below the restitution threshold)

#include "TestHelpers.H"
#include <vector>

using namespace testing_chain;

TEST(Bounce, ApexHeightsAndTimeToRest)
{
    const double g = 9.81, h0 = 0.1, e = 0.5;
    SystemParameters p = params2D();
    p.contact.restitution = e;
    p.contact.friction = 0.3;
    // Impacts slower than the threshold do not restitute. It is chosen so
    // that the last restituted flight still rises well above the resting
    // envelope (1e-3 d): the impacts are all located exactly in time
    p.contact.restitutionThreshold = 1e-2;
    p.maxStep = 1e-4;
    p.tolerance = 1e-14;
    p.maxIterations = 200;
    const SegmentProperties s = rod(0.01, 5e-4);

    ChainSystem sys(p);
    sys.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
    Chain c = Chain::uniform(Dimension::two, 1, s);
    c.setStraight(Vec3(0, h0 + s.radius(), 0), Vec3::UnitX());
    sys.addChain(c);

    std::vector<double> apex;       // from the state on each ascent
    bool rising = false;
    double tRest = -1;
    while (sys.time() < 2.0)
    {
        sys.step(p.maxStep);
        const Chain& ch = sys.chains()[0];
        const double vy = ch.velocity(0).y();
        const double gap = ch.centre(0).y() - s.radius();
        if (vy > 0 && !rising)
        {
            rising = true;
            apex.push_back(gap + vy*vy/(2*g));   // exact in free flight
        }
        if (vy <= 0) rising = false;
        if (tRest < 0 && std::abs(vy) < 1e-12 && gap < 1e-9 && sys.time() > 0.1)
        {
            tRest = sys.time();
        }
    }
    ASSERT_GE(apex.size(), 4u);
    for (int n = 1; n <= 4; ++n)
    {
        const double expected = std::pow(e, 2*n)*h0;
        EXPECT_NEAR(apex[n - 1]/expected, 1.0, 1e-6) << "bounce " << n;
    }

    // Time to rest: impacts restitute while the impact speed v1 e^(k-1)
    // exceeds the threshold; the series truncated there, and its tail
    const double v1 = std::sqrt(2*g*h0);
    double T = std::sqrt(2*h0/g);
    for (int k = 1; v1*std::pow(e, k - 1) > p.contact.restitutionThreshold; ++k)
    {
        T += 2*v1*std::pow(e, k)/g;
    }
    // The final, inelastic landing: inside the resting envelope (1e-3 d)
    // the fibre is held at the end of every step, so it crosses the
    // envelope at the half-step gravity speed g h/2; rest is seen at the
    // end of a step. Tolerance: 2 steps plus that crossing time.
    const double envelope = 1e-3*s.diameter;
    const double crossing = envelope/(0.5*g*p.maxStep);
    ASSERT_GT(tRest, 0);
    EXPECT_NEAR(tRest, T, 2*p.maxStep + crossing);
    // and the truncated series is the closed form less its tail
    const double Tinf = std::sqrt(2*h0/g)*(1 + e)/(1 - e);
    EXPECT_LE(std::abs(tRest - Tinf), 2*p.contact.restitutionThreshold/(g*(1 - e)) + 2*p.maxStep + crossing);
}


// A fast impact caught by a speculative contact (the step is not cut at the
// impact time and the segment would close deeper than d/8 within it) still
// restitutes: Poisson's law on the whole compression impulse, the
// speculative pass's and the end-of-step pass's together. A flat rod hits a
// floor at 2 m/s with steps of 1 ms (2 mm of travel, d = 1 mm): it must
// leave at e v whatever the step, as with exact impact timing.
TEST(Bounce, SpeculativeImpactRestitutes)
{
    for (const double e : {0.0, 0.4, 0.9})
    {
        for (const double h : {2e-4, 1e-3})
        {
            SCOPED_TRACE("e " + std::to_string(e) + ", h " + std::to_string(h));
            SystemParameters p = params2D("impulse");
            p.exactImpactTiming = false;
            p.gravity.setZero();
            p.contact.restitution = e;
            p.contact.friction = 0.3;
            p.maxStep = h;
            p.motionFraction = 4;
            p.tolerance = 1e-12;
            p.maxIterations = 500;
            ChainSystem sys(p);
            sys.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
            Chain c = Chain::uniform(Dimension::two, 3, rod(0.01, 1e-3));
            c.setStraight(Vec3(0, 0.5e-3 + 0.37*h*2, 0), Vec3(1, 0, 0));
            c.setRigidVelocity(Vec3(0, -2, 0), Vec3::Zero());
            sys.addChain(c);
            for (int k = 0; k < 20; ++k) sys.step(h);
            ASSERT_TRUE(allFinite(sys));
            const Chain& r = sys.chains()[0];
            double vy = 0;
            for (int i = 0; i < 3; ++i) vy += r.pointVelocity(i, r.centre(i))(1)/3;
            EXPECT_NEAR(vy, 2*e, 0.02*2*e + 1e-6);
            EXPECT_GT(r.centre(1)(1), 0.5e-3 - 2e-6);     // on or above the floor
        }
    }
}
