// VALIDATION.md case 6: a chain of N segments of length l clamped at one end
// with a rotational spring k at every joint (root included) and a small
// tip load F deflects delta = F l^2 N (N+1) (2N+1) / (6 k).
// Linear theory: the geometric error is O(theta^2) with theta the largest
// joint angle, so the tolerance is a few theta^2.

#include "TestHelpers.H"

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

        for (int it = 0; it < 20000; ++it)
        {
            // keep the tip moment consistent with the deformed geometry
            Chain& cc = sys.chains()[0];
            cc.externalTorque()[N - 1] = (cc.end() - cc.centre(N - 1)).cross(Fv);
            sys.markDirty();
            sys.step(p.maxStep);
        }
        const double delta = -sys.chains()[0].end().y();
        const double expected = F*l*l*N*(N + 1)*(2*N + 1)/(6*k);
        EXPECT_NEAR(delta/expected, 1.0, 10*rootAngle*rootAngle + 1e-6) << "N = " << N;
        EXPECT_LT(sys.kineticEnergy(), 1e-30) << "not at rest";
    }
}
