/*---------------------------------------------------------------------------*\
  chainCore: contact geometry
\*---------------------------------------------------------------------------*/

#include "Geometry.H"
#include <algorithm>
#include <cmath>

namespace chainCore
{

static inline double clamp01(double x)
{
    return x < 0 ? 0 : (x > 1 ? 1 : x);
}


double closestPointOnSegment(const Vec3& a, const Vec3& b, const Vec3& x)
{
    const Vec3 ab = b - a;
    const double l2 = ab.squaredNorm();
    if (l2 <= 0) return 0;
    return clamp01((x - a).dot(ab)/l2);
}


ClosestPoints closestPoints
(
    const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2
)
{
    ClosestPoints r;
    const Vec3 d1 = q1 - p1;
    const Vec3 d2 = q2 - p2;
    const Vec3 w = p1 - p2;
    const double a = d1.squaredNorm();
    const double e = d2.squaredNorm();
    const double f = d2.dot(w);
    const double tiny = 1e-300;

    double s, t;
    if (a <= tiny && e <= tiny)
    {
        s = t = 0;
    }
    else if (a <= tiny)
    {
        s = 0;
        t = clamp01(f/e);
    }
    else
    {
        const double c = d1.dot(w);
        if (e <= tiny)
        {
            t = 0;
            s = clamp01(-c/a);
        }
        else
        {
            const double b = d1.dot(d2);
            const double denom = a*e - b*b;     // >= 0
            if (denom > 1e-12*a*e)
            {
                s = clamp01((b*f - c*e)/denom);
            }
            else
            {
                // Parallel: any s on the overlap is closest; take its middle
                const double t0 = clamp01(f/e);           // s = 0
                const double t1 = clamp01((b + f)/e);     // s = 1
                const double tm = 0.5*(t0 + t1);
                s = clamp01((tm*b - c)/a);
            }
            t = (b*s + f)/e;
            if (t < 0)
            {
                t = 0;
                s = clamp01(-c/a);
            }
            else if (t > 1)
            {
                t = 1;
                s = clamp01((b - c)/a);
            }
        }
    }
    r.s = s;
    r.t = t;
    r.p = p1 + s*d1;
    r.q = p2 + t*d2;
    r.distance = (r.p - r.q).norm();
    return r;
}


Vec3 fallbackNormal
(
    const Vec3& tA, const Vec3& tB, const Vec3& cA, const Vec3& cB,
    Dimension dim
)
{
    Vec3 n;
    if (dim == Dimension::two)
    {
        n = Vec3(-tA.y(), tA.x(), 0);
    }
    else
    {
        n = tA.cross(tB);
        if (n.squaredNorm() < 1e-20)
        {
            // parallel axes: any perpendicular to A
            n = tA.cross(std::abs(tA.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY());
        }
    }
    double nn = n.norm();
    if (!(nn > 0))
    {
        // zero-length A: use the centre line, else a fixed direction
        n = cA - cB;
        if (dim == Dimension::two) n.z() = 0;
        nn = n.norm();
        if (!(nn > 0)) { n = Vec3::UnitY(); nn = 1; }
    }
    n /= nn;
    if (n.dot(cA - cB) < 0) n = -n;
    return n;
}


int segmentPairContacts
(
    const Vec3& a0, const Vec3& a1, double rA,
    const Vec3& b0, const Vec3& b1, double rB,
    double maxGap, Dimension dim, GeometricContact out[2],
    bool crossingWayOut, double parallelCos
)
{
    const double rr = rA + rB;
    const Vec3 dA = a1 - a0;
    const Vec3 dB = b1 - b0;
    const double lA = dA.norm();
    const double lB = dB.norm();
    const Vec3 tA = lA > 0 ? Vec3(dA/lA) : Vec3::UnitX();
    const Vec3 tB = lB > 0 ? Vec3(dB/lB) : Vec3::UnitX();
    const Vec3 cA = 0.5*(a0 + a1);
    const Vec3 cB = 0.5*(b0 + b1);

    auto make = [&](const Vec3& p, const Vec3& q, int feature, GeometricContact& c)
    {
        c.pA = p;
        c.pB = q;
        const Vec3 d = p - q;
        const double dist = d.norm();
        // a normal from a near-zero distance is noise: fall back
        if (dist > 1e-9*std::max(rr, 1e-30))
        {
            c.normal = d/dist;
        }
        else
        {
            c.normal = fallbackNormal(tA, tB, cA, cB, dim);
        }
        c.gap = dist - rr;
        c.feature = feature;
    };

    const ClosestPoints cp = closestPoints(a0, a1, b0, b1);
    if (cp.distance - rr > maxGap) return 0;

    if
    (
        crossingWayOut && dim == Dimension::two && lA > 0 && lB > 0
     && cp.distance <= 1e-9*rr && std::abs(tA.dot(tB)) <= parallelCos
    )
    {
        // Axes crossing in the plane (a pair that has passed into each
        // other; nearly parallel ones are the overlap's ends, below): no
        // closest-point normal. The way out is across one of
        // the axes, the other segment moving towards its longer part until
        // its shorter part clears by rA + rB (the separating axis of the
        // two capsules nearer the crossing): of the two ways, the shorter,
        // its length the depth. (A fixed normal across the first axis
        // alone kept crossed fibres of a drum crossed for seconds, when
        // the way across the other was the short one.)
        auto across = [&](const Vec3& p0, const Vec3& t, const Vec3& q0, const Vec3& q1, double& depth)
        {
            const Vec3 n(-t.y(), t.x(), 0);
            const double s0 = (q0 - p0).dot(n), s1 = (q1 - p0).dot(n);
            const double shorter = std::min(std::abs(s0), std::abs(s1));
            const double longer = (std::abs(s0) >= std::abs(s1)) ? s0 : s1;
            depth = rr + shorter;
            // (the other segment moves along sign(longer) n)
            return Vec3((longer >= 0 ? 1.0 : -1.0)*n);
        };
        double dA, dB;
        const Vec3 moveB = across(a0, tA, b0, b1, dA);     // B across A's axis
        const Vec3 moveA = across(b0, tB, a0, a1, dB);     // A across B's axis
        GeometricContact& c = out[0];
        c.pA = cp.p;
        c.pB = cp.q;
        // (the normal points from B to A: A goes along it)
        c.normal = (dA <= dB) ? Vec3(-moveB) : moveA;
        c.gap = -std::min(dA, dB);
        c.feature = 0;
        return 1;
    }

    if (lA > 0 && lB > 0 && std::abs(tA.dot(tB)) > parallelCos)
    {
        // Overlap of B's projection on A's axis
        const double sb0 = (b0 - a0).dot(tA)/lA;
        const double sb1 = (b1 - a0).dot(tA)/lA;
        const double s0 = clamp01(std::min(sb0, sb1));
        const double s1 = clamp01(std::max(sb0, sb1));
        if ((s1 - s0)*lA > 2*rr)
        {
            // each end its own feature (1, 2), whether or not the other is
            // within the gap: a contact keeps its key (its warm start) as
            // the other end comes and goes, and the contacts within a gap
            // are those within a larger one, less those farther
            const double ends[2] = {s0, s1};
            GeometricContact e[2];
            for (int k = 0; k < 2; ++k)
            {
                const Vec3 p = a0 + ends[k]*dA;
                const Vec3 q = b0 + closestPointOnSegment(b0, b1, p)*dB;
                make(p, q, 1 + k, e[k]);
            }
            // (3D: skew axes nearly parallel that pass closest between the
            // ends cross there, and touch there: the closest points' contact
            // alone, whatever the gap)
            const bool crossing = dim == Dimension::three
             && cp.distance - rr < std::min(e[0].gap, e[1].gap) - 1e-6*rr;
            int n = 0;
            for (int k = 0; k < 2 && !crossing; ++k)
            {
                if (e[k].gap <= maxGap) out[n++] = e[k];
            }
            if (n > 0) return n;
        }
    }
    make(cp.p, cp.q, 0, out[0]);
    return 1;
}

} // namespace chainCore
