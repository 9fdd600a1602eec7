/*---------------------------------------------------------------------------*\
  chainCore: Wall
\*---------------------------------------------------------------------------*/

#include "Wall.H"
#include <cmath>

namespace chainCore
{

Wall Wall::plane(const Vec3& point, const Vec3& normal)
{
    Wall w;
    w.kind_ = Kind::plane;
    w.v_ = {point};
    if (!(normal.norm() > 0)) throw InputError("wall plane: zero normal");
    w.n_ = normal.normalized();
    return w;
}


Wall Wall::face(const std::vector<Vec3>& vertices, const Vec3& normal)
{
    if (vertices.size() < 2) throw InputError("wall face: needs >= 2 vertices");
    if (!(normal.norm() > 0)) throw InputError("wall face: zero normal");
    Wall w;
    w.kind_ = Kind::face;
    w.v_ = vertices;
    w.n_ = normal.normalized();
    return w;
}


void Wall::setMotion
(
    const Vec3& V, const Vec3& Omega, const Vec3& C, bool movesWithMotion
)
{
    V_ = V;
    Omega_ = Omega;
    C_ = C;
    moves_ = movesWithMotion;
}


void Wall::advance(double h)
{
    if (!moves_) return;
    const double w = Omega_.norm();
    Mat3 R = Mat3::Identity();
    if (w*h > 0) R = Eigen::AngleAxisd(w*h, Omega_/w).toRotationMatrix();
    for (auto& x : v_) x = C_ + R*(x - C_) + h*V_;
    n_ = R*n_;
    C_ += h*V_;
}


void Wall::bounds(Vec3& lo, Vec3& hi) const
{
    lo = hi = v_[0];
    for (const auto& x : v_)
    {
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
    }
}


bool Wall::inside(const Vec3& x) const
{
    const size_t n = v_.size();
    // orientation-independent convex test: all edge cross products have the
    // sign of the polygon's own orientation
    double sgn = 0;
    for (size_t i = 0; i < n; ++i)
    {
        const Vec3& a = v_[i];
        const Vec3& b = v_[(i + 1) % n];
        const double s = n_.dot((b - a).cross(x - a));
        if (s == 0) continue;
        if (sgn == 0) sgn = s;
        else if ((s > 0) != (sgn > 0)) return false;
    }
    return true;
}


int Wall::contacts
(
    const Vec3& a0, const Vec3& a1, double r, double maxGap,
    Dimension dim, bool includeStart, GeometricContact out[2]
) const
{
    int n = 0;
    if (kind_ == Kind::plane)
    {
        int f = 0;
        for (const Vec3* e : {&a0, &a1})
        {
            ++f;
            if (e == &a0 && !includeStart) continue;
            const double h = n_.dot(*e - v_[0]);
            if (h - r <= maxGap)
            {
                GeometricContact& c = out[n++];
                c.pA = *e;
                c.pB = *e - h*n_;
                c.normal = n_;
                c.gap = h - r;
                c.feature = f;
            }
        }
        return n;
    }

    if (segmentFace(dim))
    {
        n = segmentPairContacts(a0, a1, r, v_[0], v_.back(), 0, maxGap, dim, out);
        int m = 0;
        for (int k = 0; k < n; ++k)
        {
            GeometricContact& c = out[k];
            if (!twoSided_ && c.normal.dot(n_) < 0)
            {
                // behind the face (deep overlap): push out along its normal
                c.normal = n_;
                c.gap = n_.dot(c.pA - c.pB) - r;
            }
            const bool atStart = (c.pA - a0).squaredNorm() <= 1e-24*(1 + a0.squaredNorm());
            if (!includeStart && atStart && c.feature != 0) continue;
            out[m++] = c;
        }
        return m;
    }

    // 3D polygon: ends whose projection falls inside, else the nearest edge
    int f = 0;
    for (const Vec3* e : {&a0, &a1})
    {
        ++f;
        double h = n_.dot(*e - v_[0]);
        const Vec3 proj = *e - h*n_;
        const double side = (twoSided_ && h < 0) ? -1 : 1;
        h *= side;
        // in reach, and not so far behind the face that it belongs to the
        // other side of a thin wall
        const double behind = r + std::abs(maxGap) + (a1 - a0).norm();
        if (h - r <= maxGap && h > -behind && inside(proj))
        {
            if (e == &a0 && !includeStart) continue;
            GeometricContact& c = out[n++];
            c.pA = *e;
            c.pB = proj;
            c.normal = side*n_;
            c.gap = h - r;
            c.feature = f;
        }
    }
    if (n > 0) return n;

    GeometricContact best;
    best.normal = n_;
    best.gap = maxGap*2 + 1;
    bool found = false;
    const size_t nv = v_.size();
    for (size_t i = 0; i < nv; ++i)
    {
        GeometricContact c[2];
        const int k = segmentPairContacts
        (
            a0, a1, r, v_[i], v_[(i + 1) % nv], 0, maxGap, dim, c
        );
        for (int j = 0; j < k; ++j)
        {
            if (!found || c[j].gap < best.gap)
            {
                best = c[j];
                best.feature = 3 + int(i);
                found = true;
            }
        }
    }
    // the segment's closest point may lie over the face interior
    if (found)
    {
        double h = n_.dot(best.pA - v_[0]);
        const Vec3 proj = best.pA - h*n_;
        const double side = (twoSided_ && h < 0) ? -1 : 1;
        if (inside(proj) && side*h - r < best.gap)
        {
            best.pB = proj;
            best.normal = side*n_;
            best.gap = side*h - r;
        }
        if (!twoSided_ && best.normal.dot(n_) < 0)
        {
            best.normal = n_;
            best.gap = n_.dot(best.pA - best.pB) - r;
        }
        out[0] = best;
        return 1;
    }
    return 0;
}

bool Wall::foundWithin
(
    const GeometricContact& c, double r, double maxGap, Dimension dim
) const
{
    if (kind_ == Kind::face && segmentFace(dim) && !twoSided_ && n_.dot(c.pA - c.pB) < 0)
    {
        // behind the face: found by segmentPairContacts' distance
        return (c.pA - c.pB).norm() - r <= maxGap;
    }
    return c.gap <= maxGap;
}

} // namespace chainCore
