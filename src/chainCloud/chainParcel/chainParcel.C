/*---------------------------------------------------------------------------*\
  chainFoam: chainParcel
\*---------------------------------------------------------------------------*/

#include "chainParcel.H"
#include "chainCloud.H"
#include "transform.H"
#include "wallPolyPatch.H"
#include "emptyPolyPatch.H"
#include "symmetryPolyPatch.H"
#include "symmetryPlanePolyPatch.H"
#include "wedgePolyPatch.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(chainParcel, 0);
    defineTemplateTypeNameAndDebug(Cloud<chainParcel>, 0);
}

Foam::string Foam::chainParcel::propertyList_ =
    Foam::chainParcel::propertyList();


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::chainParcel::chainParcel
(
    const polyMesh& mesh,
    const vector& position,
    const label celli
)
:
    particle(mesh, position, celli),
    chainId_(-1),
    typeId_(0),
    birthTime_(0),
    start_(Zero),
    displacement_(Zero)
{}


Foam::chainParcel::chainParcel
(
    const polyMesh& mesh,
    const barycentric& coordinates,
    const label celli,
    const label tetFacei,
    const label tetPti
)
:
    particle(mesh, coordinates, celli, tetFacei, tetPti),
    chainId_(-1),
    typeId_(0),
    birthTime_(0),
    start_(Zero),
    displacement_(Zero)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::chainParcel::mass() const
{
    scalar m = 0;
    forAll(length_, i)
    {
        m += density_[i]*constant::mathematical::pi/4
            *sqr(diameter_[i])*length_[i];
    }
    return m;
}


Foam::scalar Foam::chainParcel::maxDiameter() const
{
    return diameter_.size() ? max(diameter_) : 0;
}


chainCore::Chain Foam::chainParcel::makeChain(chainCore::Dimension dim) const
{
    std::vector<chainCore::SegmentProperties> segs(nSegments());
    segmentProperties(segs.data());
    chainCore::Chain c(dim, segs, chainCore::RootCondition::free);
    setChainState(c);
    return c;
}


void Foam::chainParcel::segmentProperties(chainCore::SegmentProperties* s) const
{
    forAll(length_, i)
    {
        s[i].length = length_[i];
        s[i].diameter = diameter_[i];
        s[i].density = density_[i];
    }
}


void Foam::chainParcel::makeChain
(
    chainCore::Dimension dim,
    chainCore::Chain& c
) const
{
    // (the segments on the stack for fibres of up to 16 segments)
    constexpr label nStack = 16;
    const label n = nSegments();
    chainCore::SegmentProperties onStack[nStack];
    std::vector<chainCore::SegmentProperties> onHeap(n > nStack ? n : 0);
    chainCore::SegmentProperties* segs = (n > nStack) ? onHeap.data() : onStack;
    segmentProperties(segs);
    c.remake(dim, segs, int(n), chainCore::RootCondition::free);
    setChainState(c);
}


void Foam::chainParcel::setChainState(chainCore::Chain& c) const
{
    const label n = nSegments();
    for (label j = 0; j < n - 1; ++j)
    {
        chainCore::JointProperties jp;
        jp.stiffness = stiffness_[j];
        jp.damping = damping_[j];
        c.setJoint(j, jp);
    }
    constexpr label nStack = 16;
    chainCore::Quat onStack[nStack];
    std::vector<chainCore::Quat> onHeap(n > nStack ? n : 0);
    chainCore::Quat* q = (n > nStack) ? onHeap.data() : onStack;
    for (label i = 0; i < n; ++i)
    {
        q[i] = chainCore::Quat
        (
            quaternions_[4*i], quaternions_[4*i + 1],
            quaternions_[4*i + 2], quaternions_[4*i + 3]
        );
    }
    c.setConfiguration(chainCore::Vec3(start_.x(), start_.y(), start_.z()), q, int(n));
    c.setSpeeds(speeds_.cdata(), int(speeds_.size()));
}


void Foam::chainParcel::storeChain(const chainCore::Chain& c)
{
    const label n = c.nSegments();
    length_.setSize(n);
    diameter_.setSize(n);
    density_.setSize(n);
    stiffness_.setSize(max(n - 1, 0));
    damping_.setSize(max(n - 1, 0));
    quaternions_.setSize(4*n);
    for (label i = 0; i < n; ++i)
    {
        length_[i] = c.segment(i).length;
        diameter_[i] = c.segment(i).diameter;
        density_[i] = c.segment(i).density;
        const chainCore::Quat& q = c.orientation(i);
        quaternions_[4*i] = q.w();
        quaternions_[4*i + 1] = q.x();
        quaternions_[4*i + 2] = q.y();
        quaternions_[4*i + 3] = q.z();
    }
    for (label j = 0; j < n - 1; ++j)
    {
        stiffness_[j] = c.joint(j).stiffness;
        damping_[j] = c.joint(j).damping;
    }
    const chainCore::Vec3& r0 = c.start();
    start_ = vector(r0.x(), r0.y(), r0.z());
    const chainCore::VecX& u = c.speeds();
    speeds_.setSize(u.size());
    forAll(speeds_, k) speeds_[k] = u(k);
}


Foam::vector Foam::chainParcel::massCentre(chainCore::Dimension dim) const
{
    const chainCore::Vec3 x = makeChain(dim).massCentre();
    return vector(x.x(), x.y(), x.z());
}


bool Foam::chainParcel::move
(
    chainCloud& cloud,
    trackingData& td,
    const scalar trackTime
)
{
    td.switchProcessor = false;
    td.keepParticle = true;

    while (td.keepParticle && !td.switchProcessor && stepFraction() < 1)
    {
        const scalar f = 1 - stepFraction();
        trackToAndHitFace(f*displacement_, f, cloud, td);
    }

    return td.keepParticle;
}


bool Foam::chainParcel::hitPatch(chainCloud& cloud, trackingData& td)
{
    const polyPatch& pp = mesh().boundaryMesh()[patch()];

    if (pp.coupled() || isA<wallPolyPatch>(pp))
    {
        return false;
    }
    if (isA<emptyPolyPatch>(pp) || isA<symmetryPlanePolyPatch>(pp)
     || isA<symmetryPolyPatch>(pp) || isA<wedgePolyPatch>(pp))
    {
        // The chains move in the plane of a 2D mesh; a centre that touches
        // an empty or symmetry face by round-off stays where it is
        stepFraction() = 1;
        return true;
    }

    if (cloud.isWall(patch()))
    {
        // a rebound patch (gas inlet): treated as a wall
        hitWallPatch(cloud, td);
        return true;
    }

    // Any other patch is an exit: counted, then the chain is removed
    cloud.exitThroughPatch(*this, patch());
    td.keepParticle = false;
    return true;
}


void Foam::chainParcel::hitProcessorPatch(chainCloud&, trackingData& td)
{
    td.switchProcessor = true;
}


void Foam::chainParcel::hitWallPatch(chainCloud& cloud, trackingData&)
{
    cloud.centreAtWall();
    stepFraction() = 1;
}


void Foam::chainParcel::transformProperties(const tensor& T)
{
    particle::transformProperties(T);
    start_ = transform(T, start_);
    displacement_ = transform(T, displacement_);
    // rotate the orientations: q' = qT q
    const chainCore::Mat3 R
    (
        (chainCore::Mat3() <<
            T.xx(), T.xy(), T.xz(),
            T.yx(), T.yy(), T.yz(),
            T.zx(), T.zy(), T.zz()).finished()
    );
    const chainCore::Quat qT(R);
    const label n = nSegments();
    for (label i = 0; i < n; ++i)
    {
        chainCore::Quat q
        (
            quaternions_[4*i], quaternions_[4*i + 1],
            quaternions_[4*i + 2], quaternions_[4*i + 3]
        );
        q = qT*q;
        quaternions_[4*i] = q.w();
        quaternions_[4*i + 1] = q.x();
        quaternions_[4*i + 2] = q.y();
        quaternions_[4*i + 3] = q.z();
    }
    // speeds: translation velocity and angular velocities are vectors
    // (3D: 3 + 3N; 2D rotations about z stay about z)
    if (speeds_.size() == 3 + 3*n)
    {
        for (label k = 0; k < n + 1; ++k)
        {
            vector v(speeds_[3*k], speeds_[3*k + 1], speeds_[3*k + 2]);
            v = transform(T, v);
            speeds_[3*k] = v.x();
            speeds_[3*k + 1] = v.y();
            speeds_[3*k + 2] = v.z();
        }
    }
    else if (speeds_.size() == 2 + n)
    {
        vector v(speeds_[0], speeds_[1], 0);
        v = transform(T, v);
        speeds_[0] = v.x();
        speeds_[1] = v.y();
    }
}


void Foam::chainParcel::transformProperties(const vector& separation)
{
    particle::transformProperties(separation);
    // the argument is the displacement from the face hit to its image
    start_ += separation;
}


// ************************************************************************* //
