/*---------------------------------------------------------------------------*\
  chainCore

Description
    Contact geometry of slender segments (capsules of radius d/2 around the
    axis) with each other and with walls.

    closestPoints(): closest points of two segments, robust for parallel,
    collinear and zero-length segments (Ericson, Real-Time Collision
    Detection, 2005, sec. 5.1.9, with the parallel case resolved to the
    middle of the overlap instead of an arbitrary end).

    segmentPairContacts(): one contact at the closest points, or two at the
    ends of the overlap when the axes are within parallelAngle of each other
    (a fibre lying along another or along a wall rests on two points and
    does not rock about one). With crossingWayOut, two capsules whose axes
    cross in the plane (2D: no closest-point normal) touch along the
    shorter way out, across one axis or the other, that way's length the
    depth (two fibres; a wall has its own side to push out to).

\*---------------------------------------------------------------------------*/
#ifndef chainCore_Geometry_H
#define chainCore_Geometry_H

#include "Types.H"

namespace chainCore
{

struct ClosestPoints
{
    double s = 0, t = 0;    // parameters in [0,1] on the first and second
    Vec3 p, q;              // points on the first and second segment
    double distance = 0;
};

//- Closest points of segments [p1,q1] and [p2,q2]
ClosestPoints closestPoints
(
    const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2
);

//- Closest point on segment [a,b] to x; returns the parameter in [0,1]
double closestPointOnSegment(const Vec3& a, const Vec3& b, const Vec3& x);

//- A contact point candidate between shape A and shape B
struct GeometricContact
{
    Vec3 pA = Vec3::Zero(), pB = Vec3::Zero();   // points on the axes
    Vec3 normal = Vec3::UnitY();                 // unit, from B towards A
    double gap = 0;         // distance minus radii (< 0: overlap)
    int feature = 0;
};

//- Normal from B to A when the axes touch or cross: perpendicular to both
//  (or to A, in the plane for 2D), oriented from cB towards cA
Vec3 fallbackNormal
(
    const Vec3& tA, const Vec3& tB, const Vec3& cA, const Vec3& cB,
    Dimension dim
);

//- Contacts between capsule A [a0,a1] radius rA and capsule B [b0,b1]
//  radius rB whose gap is below maxGap; writes up to 2, returns the count
int segmentPairContacts
(
    const Vec3& a0, const Vec3& a1, double rA,
    const Vec3& b0, const Vec3& b1, double rB,
    double maxGap, Dimension dim, GeometricContact out[2],
    bool crossingWayOut = false,
    double parallelCos = 0.9961946980917455   // cos(5 deg)
);

} // namespace chainCore

#endif
