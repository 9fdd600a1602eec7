/*---------------------------------------------------------------------------*\
  chainFoam: chainParcel input/output
\*---------------------------------------------------------------------------*/

#include "chainParcel.H"
#include "IOstreams.H"
#include "IOField.H"
#include "CompactIOField.H"
#include "scalarFieldIOField.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::chainParcel::chainParcel
(
    const polyMesh& mesh,
    Istream& is,
    bool readFields,
    bool newFormat
)
:
    particle(mesh, is, readFields, newFormat),
    chainId_(-1),
    typeId_(0),
    start_(Zero),
    displacement_(Zero)
{
    if (readFields)
    {
        // The same token stream in ASCII and binary (parallel transfer)
        is  >> chainId_ >> typeId_ >> start_ >> displacement_
            >> length_ >> diameter_ >> density_
            >> stiffness_ >> damping_ >> quaternions_ >> speeds_;
    }

    is.check(FUNCTION_NAME);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::chainParcel::readFields(Cloud<chainParcel>& c)
{
    const bool valid = c.size();

    particle::readFields(c);

    IOField<label> chainId(c.fieldIOobject("chainId", IOobject::MUST_READ), valid);
    c.checkFieldIOobject(c, chainId);
    IOField<label> typeId(c.fieldIOobject("typeId", IOobject::MUST_READ), valid);
    c.checkFieldIOobject(c, typeId);
    IOField<vector> start(c.fieldIOobject("chainStart", IOobject::MUST_READ), valid);
    c.checkFieldIOobject(c, start);

    #define readFF(var, name)                                                 \
        scalarFieldCompactIOField var                                         \
        (                                                                     \
            c.fieldIOobject(name, IOobject::MUST_READ),                       \
            valid                                                             \
        );                                                                    \
        c.checkFieldFieldIOobject(c, var);

    readFF(length, "segmentLength")
    readFF(diameter, "segmentDiameter")
    readFF(density, "segmentDensity")
    readFF(stiffness, "jointStiffness")
    readFF(damping, "jointDamping")
    readFF(quaternions, "chainQuaternions")
    readFF(speeds, "chainSpeeds")
    #undef readFF

    label i = 0;
    for (chainParcel& p : c)
    {
        p.chainId_ = chainId[i];
        p.typeId_ = typeId[i];
        p.start_ = start[i];
        p.length_ = length[i];
        p.diameter_ = diameter[i];
        p.density_ = density[i];
        p.stiffness_ = stiffness[i];
        p.damping_ = damping[i];
        p.quaternions_ = quaternions[i];
        p.speeds_ = speeds[i];

        const label n = p.length_.size();
        if
        (
            n < 1 || p.diameter_.size() != n || p.density_.size() != n
         || p.stiffness_.size() != n - 1 || p.damping_.size() != n - 1
         || p.quaternions_.size() != 4*n
         || (p.speeds_.size() != 2 + n && p.speeds_.size() != 3 + 3*n)
        )
        {
            FatalIOError(FUNCTION_NAME, __FILE__, __LINE__, length.objectPath(), -1, -1)
                << "Chain " << p.chainId_ << " (entry " << i << ") of cloud "
                << c.name() << " has inconsistent field sizes: "
                << n << " segments, " << p.diameter_.size() << " diameters, "
                << p.density_.size() << " densities, "
                << p.stiffness_.size() << " joint stiffnesses, "
                << p.damping_.size() << " joint dampings, "
                << p.quaternions_.size() << " quaternion components, "
                << p.speeds_.size() << " speeds" << nl
                << "    expected N, N, N, N-1, N-1, 4N and 2+N (2D) or 3+3N (3D)"
                << exit(FatalIOError);
        }
        ++i;
    }
}


void Foam::chainParcel::writeFields(const Cloud<chainParcel>& c)
{
    particle::writeFields(c);

    const label np = c.size();
    const bool valid = np;

    IOField<label> chainId(c.fieldIOobject("chainId", IOobject::NO_READ), np);
    IOField<label> typeId(c.fieldIOobject("typeId", IOobject::NO_READ), np);
    IOField<label> nSeg(c.fieldIOobject("nSegments", IOobject::NO_READ), np);
    IOField<vector> start(c.fieldIOobject("chainStart", IOobject::NO_READ), np);
    IOField<vector> U(c.fieldIOobject("U", IOobject::NO_READ), np);
    IOField<scalar> d(c.fieldIOobject("d", IOobject::NO_READ), np);

    #define newFF(var, name)                                                  \
        scalarFieldCompactIOField var                                         \
        (                                                                     \
            c.fieldIOobject(name, IOobject::NO_READ),                         \
            np                                                                \
        );

    newFF(length, "segmentLength")
    newFF(diameter, "segmentDiameter")
    newFF(density, "segmentDensity")
    newFF(stiffness, "jointStiffness")
    newFF(damping, "jointDamping")
    newFF(quaternions, "chainQuaternions")
    newFF(speeds, "chainSpeeds")
    #undef newFF

    // Largest number of segments over all processors: one node field per
    // end point, the same set on every processor
    label nMax = 0;
    for (const chainParcel& p : c) nMax = max(nMax, p.nSegments());
    reduce(nMax, maxOp<label>());

    PtrList<IOField<vector>> nodes(nMax + 1);
    forAll(nodes, k)
    {
        nodes.set
        (
            k,
            new IOField<vector>
            (
                c.fieldIOobject("node" + Foam::name(k), IOobject::NO_READ),
                np
            )
        );
    }

    label i = 0;
    for (const chainParcel& p : c)
    {
        chainId[i] = p.chainId_;
        typeId[i] = p.typeId_;
        nSeg[i] = p.nSegments();
        start[i] = p.start_;
        // the mass-centre velocity leads the speeds (2 or 3 components)
        const bool twoD = (p.speeds_.size() == 2 + p.nSegments());
        U[i] = vector
        (
            p.speeds_[0], p.speeds_[1], twoD ? 0 : p.speeds_[2]
        );
        d[i] = p.maxDiameter();
        length[i] = p.length_;
        diameter[i] = p.diameter_;
        density[i] = p.density_;
        stiffness[i] = p.stiffness_;
        damping[i] = p.damping_;
        quaternions[i] = p.quaternions_;
        speeds[i] = p.speeds_;

        vector x = p.start_;
        nodes[0][i] = x;
        for (label k = 0; k < nMax; ++k)
        {
            if (k < p.nSegments())
            {
                const chainCore::Quat q
                (
                    p.quaternions_[4*k], p.quaternions_[4*k + 1],
                    p.quaternions_[4*k + 2], p.quaternions_[4*k + 3]
                );
                const chainCore::Vec3 t = q.normalized()*chainCore::Vec3::UnitX();
                x += p.length_[k]*vector(t.x(), t.y(), t.z());
            }
            nodes[k + 1][i] = x;
        }
        ++i;
    }

    chainId.write(valid);
    typeId.write(valid);
    nSeg.write(valid);
    start.write(valid);
    U.write(valid);
    d.write(valid);
    length.write(valid);
    diameter.write(valid);
    density.write(valid);
    stiffness.write(valid);
    damping.write(valid);
    quaternions.write(valid);
    speeds.write(valid);
    forAll(nodes, k) nodes[k].write(valid);
}


// * * * * * * * * * * * * * * * IOstream Operators  * * * * * * * * * * * * //

Foam::Ostream& Foam::operator<<(Ostream& os, const chainParcel& p)
{
    os  << static_cast<const particle&>(p)
        << token::SPACE << p.chainId_
        << token::SPACE << p.typeId_
        << token::SPACE << p.start_
        << token::SPACE << p.displacement_
        << token::SPACE << p.length_
        << token::SPACE << p.diameter_
        << token::SPACE << p.density_
        << token::SPACE << p.stiffness_
        << token::SPACE << p.damping_
        << token::SPACE << p.quaternions_
        << token::SPACE << p.speeds_;

    os.check(FUNCTION_NAME);
    return os;
}


// ************************************************************************* //
