// VALIDATION.md case 3: a segment lying on an incline stays at rest when
// tan(theta) <= mu, else slides with a = g (sin theta - mu cos theta)

#include "TestHelpers.H"

using namespace testing_chain;

namespace
{

struct Incline
{
    ChainSystem sys;
    Vec3 down;      // unit vector down the slope

    Incline(double thetaDeg, double mu, const std::string& model = "impulse")
    :
        sys(makeParams(mu, model))
    {
        const double th = thetaDeg*pi/180;
        const Vec3 n(-std::sin(th), std::cos(th), 0);
        down = Vec3(-std::cos(th), -std::sin(th), 0);
        sys.addWall(Wall::plane(Vec3::Zero(), n));
        const SegmentProperties s = rod(0.01, 5e-4);
        Chain c = Chain::uniform(Dimension::two, 1, s);
        // axis along the slope, resting on it (soft model: at its static overlap)
        const double r = s.radius();
        const Vec3 axis = -down;
        c.setStraight(r*n - 0.5*s.length*axis, axis);
        sys.addChain(c);
    }

    static SystemParameters makeParams(double mu, const std::string& model)
    {
        SystemParameters p = params2D(model);
        p.contact.friction = mu;
        p.contact.restitution = 0.5;
        p.tolerance = 1e-14;
        p.maxIterations = 500;
        p.maxStep = 1e-4;
        p.contact.stiffness = 50;
        return p;
    }

    Vec3 position() const { return sys.chains()[0].centre(0); }
    Vec3 velocity() const { return sys.chains()[0].velocity(0); }
};

} // namespace


TEST(Incline, StickBelowFrictionAngleCreepsLessThan1nm)
{
    const double mu = 0.5;
    const double thc = std::atan(mu)*180/pi;
    Incline inc(thc - 0.1, mu);
    const Vec3 x0 = inc.position();
    for (int k = 0; k < 100000; ++k) inc.sys.step(1e-4);
    EXPECT_LT((inc.position() - x0).norm(), 1e-9);
}


TEST(Incline, SlideAboveFrictionAngleAtCoulombAcceleration)
{
    const double mu = 0.5, g = 9.81;
    const double thDeg = std::atan(mu)*180/pi + 0.1;
    const double th = thDeg*pi/180;
    Incline inc(thDeg, mu);
    const Vec3 x0 = inc.position();
    const double t = 0.5;
    for (int k = 0; k < 5000; ++k) inc.sys.step(1e-4);
    const double a = g*(std::sin(th) - mu*std::cos(th));
    const double v = inc.velocity().dot(inc.down);
    const double s = (inc.position() - x0).dot(inc.down);
    EXPECT_NEAR(v/(a*t), 1.0, 1e-6);
    EXPECT_NEAR(s/(0.5*a*t*t), 1.0, 1e-6);
}


TEST(Incline, FrictionlessSlideAtGSinTheta)
{
    const double g = 9.81, th = 10*pi/180;
    Incline inc(10, 0.0);
    for (int k = 0; k < 2000; ++k) inc.sys.step(1e-4);
    EXPECT_NEAR(inc.velocity().dot(inc.down)/(g*std::sin(th)*0.2), 1.0, 1e-6);
}
