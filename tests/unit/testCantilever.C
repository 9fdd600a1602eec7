// VALIDATION.md case 6: a chain of N segments of length l clamped at one end
// with a rotational spring k at every joint (root included) and a small
// tip load F deflects delta = F l^2 N (N+1) (2N+1) / (6 k).
// Linear theory: the geometric error is O(theta^2) with theta the largest
// joint angle, so the tolerance is a few theta^2.

#include "TestHelpers.H"
#include <vector>

using namespace testing_chain;

TEST(Cantilever, TipDeflectionWithJointStiffness)
{
    for (int N : {1, 3, 5})
    {
        const double l = 0.01, k = 1e-4, c = 5e-7;
        const double rootAngle = 1e-3;
        const double F = rootAngle*k/(N*l);       // root moment F N l
        SystemParameters p = params2D();
        p.gravity.setZero();
        p.maxStep = 1e-5;
        ChainSystem sys(p);
        Chain ch = Chain::uniform(Dimension::two, N, rod(l, 5e-4), RootCondition::clamped);
        ch.setStraight(Vec3::Zero(), Vec3::UnitX());
        ch.setAllJoints({k, c});
        ch.setRootSpring({k, c}, Vec3::UnitX());
        // tip load: force at the last centre plus its moment about that centre
        const Vec3 Fv(0, -F, 0);
        ch.externalForce()[N - 1] = Fv;
        ch.externalTorque()[N - 1] = (0.5*l*Vec3::UnitX()).cross(Fv);
        sys.addChain(ch);

        const double Fdelta = F*F*l*l*N*N*N/k;     // strain energy scale
        // 1 s: the slowest mode (damping ratio ~0.3, ~100 rad/s) decays e^-30
        for (int it = 0; it < 100000; ++it)
        {
            // keep the tip moment consistent with the deformed geometry
            Chain& cc = sys.chains()[0];
            cc.externalTorque()[N - 1] = (cc.end() - cc.centre(N - 1)).cross(Fv);
            sys.markDirty();
            sys.step(p.maxStep);
        }
        const double delta = -sys.chains()[0].end().y();
        const double expected = F*l*l*N*(N + 1)*(2*N + 1)/(6*k);

        // The exact (geometrically nonlinear) equilibrium for this dead
        // load: k theta_j = F sum_{i>=j} l cos(Theta_i), Theta_i = sum_{m<=i} theta_m
        std::vector<double> th(N, 0.0), Th(N);
        for (int it = 0; it < 100; ++it)
        {
            double acc = 0;
            for (int i = 0; i < N; ++i) { acc += th[i]; Th[i] = acc; }
            for (int j = 0; j < N; ++j)
            {
                double arm = 0;
                for (int i = j; i < N; ++i) arm += l*std::cos(Th[i]);
                th[j] = F*arm/k;
            }
        }
        double exact = 0, acc = 0;
        for (int i = 0; i < N; ++i) { acc += th[i]; exact += l*std::sin(acc); }
        const double tipAngle = acc;

        EXPECT_NEAR(delta/exact, 1.0, 1e-6) << "N = " << N;
        // the linear formula holds to O(tip angle^2)
        EXPECT_NEAR(delta/expected, 1.0, tipAngle*tipAngle) << "N = " << N;
        EXPECT_LT(sys.kineticEnergy(), 1e-16*Fdelta) << "not at rest";
    }
}
