/*---------------------------------------------------------------------------*\
  chainCore

Class
    chainCore::Wall

Description
    An infinitely heavy body that segments collide with: an infinite plane,
    or a face (a line segment in 2D, a planar convex polygon in 3D; the
    faces of the mesh's wall patches and the drum's flights).

    Every wall has a rigid velocity field v(x) = V + Omega x (x - C) that the
    contact models see. With movesWithMotion the geometry itself moves with
    that field (a flight turning with the drum); without, only its surface
    moves (a drum shell turning about its own axis keeps its place).

    The normal points into the domain, towards the fibres.

\*---------------------------------------------------------------------------*/
#ifndef chainCore_Wall_H
#define chainCore_Wall_H

#include "Geometry.H"
#include <vector>

namespace chainCore
{

class Wall
{
public:

    enum class Kind { plane, face };

    //- Infinite plane through point with (inward) normal
    static Wall plane(const Vec3& point, const Vec3& normal);

    //- Face from its vertices (2 in 2D, >= 3 in 3D) with (inward) normal
    static Wall face(const std::vector<Vec3>& vertices, const Vec3& normal);

    //- Rigid velocity field; movesWithMotion: the geometry follows it
    void setMotion
    (
        const Vec3& V, const Vec3& Omega, const Vec3& C, bool movesWithMotion
    );

    Vec3 velocityAt(const Vec3& x) const { return V_ + Omega_.cross(x - C_); }

    //- Move the geometry over h (only when movesWithMotion)
    void advance(double h);

    Kind kind() const { return kind_; }
    const Vec3& normal() const { return n_; }
    const std::vector<Vec3>& vertices() const { return v_; }
    bool moves() const { return moves_; }
    const Vec3& linearVelocity() const { return V_; }
    const Vec3& angularVelocity() const { return Omega_; }
    const Vec3& rotationCentre() const { return C_; }

    //- A free-standing plate (a flight) is hit from both sides: the
    //  contact normal then follows the side the segment is on. A face of a
    //  closed boundary is one-sided: a segment behind it is pushed back
    //  along its normal.
    void setTwoSided(bool b) { twoSided_ = b; }
    bool twoSided() const { return twoSided_; }

    //- Axis-aligned bounds (faces only)
    void bounds(Vec3& lo, Vec3& hi) const;

    //- Contacts of capsule [a0,a1] radius r with this wall, gap <= maxGap;
    //  includeStart = false skips a contact at a0 alone (a joint already
    //  covered by the previous segment). Up to 2 written.
    int contacts
    (
        const Vec3& a0, const Vec3& a1, double r, double maxGap,
        Dimension dim, bool includeStart, GeometricContact out[2]
    ) const;

    //- Whether contacts(..., maxGap) would report contact c of a capsule
    //  of radius r that a search with a larger gap reported: its gap within
    //  maxGap, except behind a one-sided segment face (2D), which is found
    //  by its distance from the face (within maxGap) but given its depth
    //  along the face's normal, so that the search with the larger gap
    //  holds more of them (a capsule behind the line of a face, beyond its
    //  end: the drum's polygon near its vertices). A contact list of a
    //  wider search kept only where this holds is the narrower search's,
    //  for planes and segment faces
    bool foundWithin
    (
        const GeometricContact& c, double r, double maxGap, Dimension dim
    ) const;

    int tag = -1;       // user's label (e.g. patch index)

private:

    bool inside(const Vec3& x) const;   // projection inside the polygon

    //- A face met as a line segment (2D, or two vertices)
    bool segmentFace(Dimension dim) const
    {
        return dim == Dimension::two || v_.size() == 2;
    }

    Kind kind_ = Kind::plane;
    std::vector<Vec3> v_;
    Vec3 n_ = Vec3::UnitY();
    Vec3 V_ = Vec3::Zero(), Omega_ = Vec3::Zero(), C_ = Vec3::Zero();
    bool moves_ = false;
    bool twoSided_ = false;
};

} // namespace chainCore

#endif
