// Spring-dashpot models: the same inputs (e, mu) mean the same physics as in
// the impulse model. References: the linear oscillator (restitution
// exp(-zeta pi/sqrt(1-zeta^2)) = e by construction of zeta, contact time
// pi/omega_d) and Hertz theory (contact time 2.868 (m*^2/(R* E*^2 v))^(1/5)).

#include "TestHelpers.H"

using namespace testing_chain;

namespace
{

// Two equal segments meeting broadside at +-v0 (2D, no gravity)
struct HeadOn
{
    double vAfter = 0, contactTime = 0;
};

HeadOn headOn(const std::string& model, const ContactParameters& cp, double v0)
{
    SystemParameters p = params2D(model);
    p.gravity.setZero();
    p.contact = cp;
    p.softFraction = 0.01;
    ChainSystem sys(p);
    const SegmentProperties s = rod(0.01, 5e-4);
    for (int k = 0; k < 2; ++k)
    {
        Chain c = Chain::uniform(Dimension::two, 1, s);
        const double y = (k == 0 ? -1 : 1)*(s.radius() + 1e-5);
        c.setStraight(Vec3(0, y, 0), Vec3::UnitX());
        c.setRigidVelocity(Vec3(0, k == 0 ? v0 : -v0, 0), Vec3::Zero());
        sys.addChain(c);
    }
    HeadOn r;
    double tIn = -1, tOut = -1;
    const double h = sys.stableTimeStep();
    for (int it = 0; it < 200000 && tOut < 0; ++it)
    {
        sys.step(h);
        const double gap = sys.chains()[1].centre(0).y() - sys.chains()[0].centre(0).y() - s.diameter;
        if (gap < 0 && tIn < 0) tIn = sys.time();
        if (gap >= 0 && tIn > 0) tOut = sys.time();
    }
    r.vAfter = sys.chains()[1].velocity(0).y();
    r.contactTime = tOut - tIn;
    return r;
}

} // namespace


TEST(SoftContact, LinearSpringDashpotRestitutionAndContactTime)
{
    for (double e : {0.9, 0.5})
    {
        ContactParameters cp;
        cp.restitution = e;
        cp.stiffness = 200;
        const double v0 = 0.5;
        const HeadOn r = headOn("linearSpringDashpot", cp, v0);
        const double m = rod(0.01, 5e-4).mass(), mEff = m/2;
        const double z = -std::log(e)/std::sqrt(pi*pi + std::log(e)*std::log(e));
        const double w0 = std::sqrt(cp.stiffness/mEff);
        const double tc = pi/(w0*std::sqrt(1 - z*z));
        // Reference: the 1-DOF oscillator m x'' = -max(0, k x + c x') for the
        // overlap x, integrated here with RK4 at 1e5 steps per contact; the
        // no-tension cut-off makes the rebound a little faster than e v0
        double x = 0, v = 2*v0, t = 0;
        const double dt = tc/1e5, c = 2*z*std::sqrt(mEff*cp.stiffness);
        auto acc = [&](double xx, double vv)
        {
            return -std::max(0.0, cp.stiffness*xx + c*vv)/mEff;
        };
        do
        {
            const double k1x = v, k1v = acc(x, v);
            const double k2x = v + 0.5*dt*k1v, k2v = acc(x + 0.5*dt*k1x, v + 0.5*dt*k1v);
            const double k3x = v + 0.5*dt*k2v, k3v = acc(x + 0.5*dt*k2x, v + 0.5*dt*k2v);
            const double k4x = v + dt*k3v, k4v = acc(x + dt*k3x, v + dt*k3v);
            x += dt/6*(k1x + 2*k2x + 2*k3x + k4x);
            v += dt/6*(k1v + 2*k2v + 2*k3v + k4v);
            t += dt;
        } while (x > 0);
        const double eCut = -v/(2*v0);
        EXPECT_NEAR(eCut/e, 1.0, 0.15) << "the cut-off effect is a modest one";
        // the simulation steps at t_c/100: first-order contact-event error
        EXPECT_NEAR(r.vAfter/(eCut*v0), 1.0, 0.02) << "e = " << e;
        EXPECT_NEAR(r.contactTime/t, 1.0, 0.02) << "e = " << e;
        (void)tc;
    }
}


TEST(SoftContact, HertzContactTimeIsHertzTheory)
{
    ContactParameters cp;
    cp.restitution = 1.0;
    cp.youngsModulus = 1e6;
    cp.poissonsRatio = 0.3;
    const double v0 = 0.2;     // closing speed 2 v0
    const HeadOn r = headOn("hertzMindlin", cp, v0);
    EXPECT_NEAR(r.vAfter/v0, 1.0, 1e-3);      // elastic
    const SegmentProperties s = rod(0.01, 5e-4);
    const double mEff = s.mass()/2, rEff = s.radius()/2;
    const double Estar = cp.youngsModulus/(2*(1 - cp.poissonsRatio*cp.poissonsRatio));
    const double tc = 2.868*std::pow(mEff*mEff/(rEff*Estar*Estar*2*v0), 0.2);
    EXPECT_NEAR(r.contactTime/tc, 1.0, 0.02);
}


TEST(SoftContact, SameFrictionMeaningOnAnIncline)
{
    for (const std::string model : {"linearSpringDashpot", "hertzMindlin"})
    {
        const double mu = 0.3, g = 9.81, th = 25*pi/180;    // tan 25 > 0.3: slides
        SystemParameters p = params2D(model);
        p.contact.friction = mu;
        p.contact.restitution = 0.3;
        p.contact.stiffness = 500;
        p.contact.youngsModulus = 1e7;
        ChainSystem sys(p);
        const Vec3 n(-std::sin(th), std::cos(th), 0);
        const Vec3 down(-std::cos(th), -std::sin(th), 0);
        sys.addWall(Wall::plane(Vec3::Zero(), n));
        const SegmentProperties s = rod(0.01, 5e-4);
        Chain c = Chain::uniform(Dimension::two, 1, s);
        c.setStraight(s.radius()*n - 0.5*s.length*(-down), -down);
        sys.addChain(c);
        sys.advance(0.05);                      // settle on the springs
        const double v1 = sys.chains()[0].velocity(0).dot(down);
        sys.advance(0.2);
        const double v2 = sys.chains()[0].velocity(0).dot(down);
        const double a = g*(std::sin(th) - mu*std::cos(th));
        EXPECT_NEAR((v2 - v1)/0.2/a, 1.0, 0.02) << model;
    }
}
