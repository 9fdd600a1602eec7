// VALIDATION.md case 1: compound pendulum and the small-angle modes of a
// hanging chain of N free-jointed rods (derived here from the linearised
// Lagrange equations, independently of the code under test)

#include "TestHelpers.H"
#include <Eigen/Eigenvalues>
#include <vector>

using namespace testing_chain;

namespace
{

// Angle of segment i from the downward vertical
double hangAngle(const Chain& c, int i)
{
    return std::atan2(c.axis(i).x(), -c.axis(i).y());
}

// Period from upward zero crossings of theta(t) (linear interpolation)
struct PeriodMeter
{
    std::vector<double> crossings;
    double prevT = 0, prevTh = 0;
    bool first = true;
    void add(double t, double th)
    {
        if (!first && prevTh < 0 && th >= 0)
        {
            crossings.push_back(prevT + (t - prevT)*(-prevTh)/(th - prevTh));
        }
        prevT = t; prevTh = th; first = false;
    }
    double period() const
    {
        return (crossings.back() - crossings.front())/(crossings.size() - 1);
    }
};

} // namespace


TEST(Pendulum, CompoundRodFrequencyAndEnergy)
{
    const double L = 0.1, d = 2e-3, g = 9.81;
    SystemParameters p = params2D();
    const SegmentProperties s = rod(L, d);
    // Solid cylinder pinned at one end: omega^2 = m g (L/2) / (m (L^2/3 + d^2/16))
    // (-> 3g/(2L) for a thin rod)
    const double omega = std::sqrt(g*(L/2)/(L*L/3 + d*d/16));
    const double T = 2*pi/omega;
    p.maxStep = T/1000;

    ChainSystem sys(p);
    Chain c = Chain::uniform(Dimension::two, 1, s, RootCondition::pinned);
    const double th0 = 1.0*pi/180;
    c.setAxes(Vec3::Zero(), {Vec3(std::sin(th0), -std::cos(th0), 0)});
    sys.addChain(c);

    // Energy of the oscillation: m g (L/2)(1 - cos th0)
    const double Eosc = s.mass()*g*(L/2)*(1 - std::cos(th0));
    const double Emin = -s.mass()*g*L/2;

    PeriodMeter pm;
    double E0 = 0, E1 = 0;
    int n0 = 0, n1 = 0;
    const int nPer = 100, stepsPerT = 1000;
    for (int k = 0; k < nPer*stepsPerT; ++k)
    {
        sys.step(T/stepsPerT);
        pm.add(sys.time(), hangAngle(sys.chains()[0], 0));
        const double E = sys.kineticEnergy() + sys.potentialEnergy() - Emin;
        if (k < stepsPerT) { E0 += E; ++n0; }
        if (k >= (nPer - 1)*stepsPerT) { E1 += E; ++n1; }
    }
    // finite amplitude lengthens the period by th0^2/16 = 2e-5: well inside
    EXPECT_NEAR(pm.period()/T, 1.0, 5e-3);
    EXPECT_LT(std::abs(E1/n1 - E0/n0)/Eosc, 1e-4) << "energy drift over 100 periods";
}


TEST(Pendulum, HangingChainModes)
{
    const int N = 3;
    const double L = 0.05, d = 1e-3, g = 9.81;
    const SegmentProperties s = rod(L, d);
    const double m = s.mass(), It = s.inertiaTransverse();

    // Linearised Lagrange equations: x_k = sum_{j<k} L th_j + L/2 th_k
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(N, N), K = Eigen::MatrixXd::Zero(N, N);
    for (int k = 0; k < N; ++k)
    {
        Eigen::VectorXd a = Eigen::VectorXd::Zero(N);
        for (int j = 0; j < k; ++j) a(j) = L;
        a(k) = L/2;
        M += m*a*a.transpose();
        M(k, k) += It;
        for (int j = 0; j <= k; ++j) K(j, j) += m*g*a(j);
    }
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
    const double Tfast = 2*pi/std::sqrt(es.eigenvalues().maxCoeff());

    for (int mode = 0; mode < N; ++mode)
    {
        const double w = std::sqrt(es.eigenvalues()(mode));
        const double T = 2*pi/w;
        Eigen::VectorXd v = es.eigenvectors().col(mode);
        v *= (0.5*pi/180)/v.cwiseAbs().maxCoeff();

        SystemParameters p = params2D();
        p.maxStep = Tfast/1000;
        ChainSystem sys(p);
        Chain c = Chain::uniform(Dimension::two, N, s, RootCondition::pinned);
        std::vector<Vec3> axes;
        for (int j = 0; j < N; ++j) axes.emplace_back(std::sin(v(j)), -std::cos(v(j)), 0);
        c.setAxes(Vec3::Zero(), axes);
        sys.addChain(c);

        PeriodMeter pm;
        const double tEnd = 10*T;
        while (sys.time() < tEnd)
        {
            sys.step(p.maxStep);
            pm.add(sys.time(), hangAngle(sys.chains()[0], 0)*(v(0) > 0 ? 1 : -1));
        }
        ASSERT_GE(pm.crossings.size(), 5u);
        EXPECT_NEAR(pm.period()/T, 1.0, 5e-3) << "mode " << mode;
    }
}


TEST(Pendulum, RigidLimitSwingsAsOneCompoundRod)
{
    // A pinned straight chain of 3 segments locked rigid is a compound rod
    // of length 3L: omega^2 = g (3L/2) / ((3L)^2/3 + d^2/16)
    const double L = 0.03, d = 1e-3, g = 9.81;
    const double Ltot = 3*L;
    const double omega = std::sqrt(g*(Ltot/2)/(Ltot*Ltot/3 + d*d/16));
    const double T = 2*pi/omega;
    SystemParameters p = params2D();
    p.maxStep = T/1000;
    ChainSystem sys(p);
    Chain c = Chain::uniform(Dimension::two, 3, rod(L, d), RootCondition::pinned);
    c.setRigid(true);
    const double th0 = 1.0*pi/180;
    c.setStraight(Vec3::Zero(), Vec3(std::sin(th0), -std::cos(th0), 0));
    sys.addChain(c);
    EXPECT_EQ(sys.chains()[0].nDofs(), 1);
    PeriodMeter pm;
    while (sys.time() < 10*T)
    {
        sys.step(p.maxStep);
        pm.add(sys.time(), hangAngle(sys.chains()[0], 0));
        ASSERT_LT(sys.chains()[0].jointAngle(0), 1e-12) << "the joints must stay locked";
    }
    EXPECT_NEAR(pm.period()/T, 1.0, 5e-3);
}
